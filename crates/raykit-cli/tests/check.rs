//! `raykit check` as a user runs it: exit codes, reports with file, line
//! and column, standard input, -D and -I.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn raykit() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_raykit"));
    command.arg("check").arg("--color=never");
    command
}

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/rayshade4-examples")
}

fn text(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned() + &String::from_utf8_lossy(&output.stderr)
}

#[test]
fn every_example_checks_without_errors() {
    let dir = examples_dir();
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .expect("the rayshade examples beside the checkout")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".ray"))
        .collect();
    scenes.sort();
    assert_eq!(scenes.len(), 14);
    // Run from the scene's folder, as rayshade is, so that includes resolve.
    let output = raykit().args(&scenes).current_dir(&dir).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(0), "{report}");
    assert!(report.contains("0 errors"), "{report}");
    assert!(report.contains("in 14 files"), "{report}");
}

#[test]
fn errors_give_file_line_and_column_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.ray");
    std::fs::write(
        &scene,
        "eyep 0 -8 0\n  sphere 1 2 3\nlight 1 flashlight 0 0 0\n",
    )
    .unwrap();
    let output = raykit().arg(&scene).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(report.contains("bad.ray:2:3"), "{report}");
    assert!(
        report.contains("`sphere` takes a radius and a centre: 4 numbers, found 3"),
        "{report}"
    );
    assert!(report.contains("bad.ray:3:9"), "{report}");
    assert!(report.contains("2 errors"), "{report}");
}

#[test]
fn unreadable_files_and_bad_arguments_exit_2() {
    let output = raykit().arg("/no/such/scene.ray").output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output).contains("cannot read /no/such/scene.ray"));
    let output = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .arg("check")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2), "no paths");
    let output = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .arg("frobnicate")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2), "unknown subcommand");
}

#[test]
fn reads_standard_input() {
    let mut child = raykit()
        .arg("-")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"sphere 1 0 0\n")
        .unwrap();
    let output = child.wait_with_output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(report.contains("<stdin>:1:1"), "{report}");
}

#[test]
fn defines_and_include_dirs() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir(&lib).unwrap();
    std::fs::write(lib.join("shapes.ray"), "#define BALL(r) sphere r 0 0 0\n").unwrap();
    let scene = dir.path().join("scene.ray");
    std::fs::write(&scene, "#include <shapes.ray>\nBALL(RADIUS)\n").unwrap();

    let output = raykit()
        .arg(&scene)
        .arg("-I")
        .arg(&lib)
        .arg("-DRADIUS=2")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));

    let output = raykit().arg(&scene).arg("-I").arg(&lib).output().unwrap();
    assert_eq!(
        output.status.code(),
        Some(1),
        "RADIUS undefined reads as a surface name: {}",
        text(&output)
    );

    let output = raykit().arg(&scene).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(
        report.contains("shapes.ray"),
        "the missing include is named: {report}"
    );
}

#[test]
fn errors_inside_an_include_land_in_that_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("part.ray"),
        "surface s diffuse 1 1 1\nbox s 0 0 0 1 1\n",
    )
    .unwrap();
    let scene = dir.path().join("main.ray");
    std::fs::write(&scene, "/* top */\n#include \"part.ray\"\n").unwrap();
    let output = raykit().arg(&scene).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(report.contains("part.ray:2:1"), "{report}");
}
