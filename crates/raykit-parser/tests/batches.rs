//! Read in batches of any size, a scene gives the tree and the errors of a
//! whole parse: a batch never ends inside an item, and aggregates, errors
//! and recovery carry over from one batch to the next.

use std::path::{Path, PathBuf};

use raykit_parser::MAX_PARSED_NESTING;
use raykit_preprocessor::{DiskLoader, FileLoader};

mod common;

use common::{check_readings, cut, in_batches};

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/rayshade4-examples")
}

#[test]
fn every_example_reads_the_same_in_batches() {
    let mut checked = 0;
    for entry in std::fs::read_dir(examples_dir()).expect("the rayshade examples") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ray") {
            let bytes = DiskLoader.load(&path).unwrap();
            let readings = [in_batches(&[1, 2, 3, 5, 17, 4096]), cut(400, &[17, 4096])].concat();
            check_readings(Some(&path), &bytes, &readings).unwrap();
            checked += 1;
        }
    }
    assert_eq!(checked, 14);
}

#[test]
fn aggregates_and_errors_carry_over_between_batches() {
    let text = "\
surface red diffuse 1 0 0
name thing grid 2 2 2
  sphere red 1 0 0 0
  eyep 0 0 0
  list sphere 1 2 3 end translate 1 0 0 texture checker red red
  box red 0 0 0 1 1
  ) ( 3
end rotate 0 0 1 90
end
name one sphere 1 0 0 0 scale 2 2 2
difference sphere 1 0 0 0 sphere 2 0 0 0 end
object thing translate 0 0 (1 + 2)
define broken (2.5 sphere 1 0 0 0 sphere 2 0 0 0) 2.5
sphere 1 0 0 0 sphere 2 (0 sphere 1 0 0 0 sphere 3 0 0 0
list
  union box 0 0 0 1 1 1
";
    let readings = [
        in_batches(&[1, 2, 3, 4, 5, 7, 11, 1000]),
        cut(8, &[1, 3, 1000]),
        cut(23, &[2, 5, 1000]),
    ]
    .concat();
    check_readings(None, text.as_bytes(), &readings).unwrap();
}

#[test]
fn aggregates_deeper_than_the_parsed_limit_read_the_same_in_batches() {
    let depth = MAX_PARSED_NESTING + 5;
    let text = "list\n".repeat(depth) + "sphere 1 0 0 0\n" + &"end\n".repeat(depth - 2);
    // Comparing two trees this deep recurses once per level.
    std::thread::Builder::new()
        .stack_size(1 << 28)
        .spawn(move || {
            let readings = [in_batches(&[4096]), cut(4000, &[4096])].concat();
            check_readings(None, text.as_bytes(), &readings).unwrap()
        })
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn segments_read_ahead_stand_in_for_reading_them_in_order() {
    let mut text = String::from("surface red diffuse 1 0 0\ngrid 4 4 4\n");
    for i in 0..120 {
        text += &format!("  sphere red 0.4 {i} -{i}.5 0\n\tbox {i} 0 0 1 1 (1 + {i})\n");
    }
    text += "end\nsphere 2 0 0 0\n";
    let readings = [cut(8, &[7, 4096]), cut(61, &[4096])].concat();
    let taken = check_readings(None, text.as_bytes(), &readings).unwrap();
    assert!(taken > 100, "{taken} segments taken");
}

#[test]
fn segments_that_need_more_than_plain_reading_are_read_in_order() {
    let plain = "  sphere 0.4 1 2 3\n".repeat(40);
    let needs_more = [
        // Outside any aggregate.
        plain.clone(),
        // A macro, a directive, a stray character, an error, an aggregate.
        format!("#define R 0.4\nlist\n{}  sphere R 1 2 3\nend\n", plain),
        format!("list\n{plain}#if 1\n{plain}#endif\n{plain}end\n"),
        format!("list\n{plain}  sphere 1 2 3 @\n{plain}end\n"),
        format!("list\n{plain}  sphere 1 2 3\n{plain}end\n"),
        format!("list\n{plain}  list {plain} end\n{plain}end\n"),
    ];
    let readings = [cut(8, &[1, 5, 4096]), cut(61, &[5, 4096])].concat();
    for (case, text) in needs_more.iter().enumerate() {
        let taken = check_readings(None, text.as_bytes(), &readings).unwrap();
        // Outside any aggregate, or with a macro defined, none can be.
        if case < 2 {
            assert_eq!(taken, 0, "{text}");
        }
    }
}
