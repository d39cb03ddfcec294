//! Read in batches of any size, a scene gives the tree and the errors of a
//! whole parse: a batch never ends inside an item, and aggregates, errors
//! and recovery carry over from one batch to the next.

use std::path::{Path, PathBuf};

use raykit_parser::MAX_PARSED_NESTING;
use raykit_preprocessor::{DiskLoader, FileLoader};

mod common;

use common::check_batches;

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
            check_batches(Some(&path), &bytes, &[1, 2, 3, 5, 17, 4096]).unwrap();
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
    check_batches(None, text.as_bytes(), &[1, 2, 3, 4, 5, 7, 11, 1000]).unwrap();
}

#[test]
fn aggregates_deeper_than_the_parsed_limit_read_the_same_in_batches() {
    let depth = MAX_PARSED_NESTING + 5;
    let text = "list\n".repeat(depth) + "sphere 1 0 0 0\n" + &"end\n".repeat(depth - 2);
    // Comparing two trees this deep recurses once per level.
    std::thread::Builder::new()
        .stack_size(1 << 28)
        .spawn(move || check_batches(None, text.as_bytes(), &[4096]).unwrap())
        .unwrap()
        .join()
        .unwrap();
}
