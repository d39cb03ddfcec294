//! `raykit fmt` as a user runs it: in place, `--check`, `--diff`, standard
//! input, options from `raykit.toml`, and files left alone when they must
//! be.

use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};

const MESSY: &str = "fov   45\nlist sphere 1 0 0 0   end\n";
const TIDY: &str = "fov 45\nlist\n\tsphere 1 0 0 0\nend\n";

fn fmt(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raykit"))
        .arg("fmt")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn scene(dir: &Path, name: &str, text: &[u8]) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn rewrites_files_in_place_keeping_permissions() {
    let dir = tempfile::tempdir().unwrap();
    let path = scene(dir.path(), "a.ray", MESSY.as_bytes());
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
    let output = fmt(&["a.ray"], dir.path());
    assert!(output.status.success(), "{output:?}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), TIDY);
    let mode = std::fs::metadata(&path).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o640);
    // No temporary file is left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn leaves_formatted_files_unwritten() {
    let dir = tempfile::tempdir().unwrap();
    let path = scene(dir.path(), "a.ray", TIDY.as_bytes());
    let before = std::fs::metadata(&path).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    assert!(fmt(&["."], dir.path()).status.success());
    assert_eq!(
        std::fs::metadata(&path).unwrap().modified().unwrap(),
        before
    );
}

#[test]
fn check_lists_what_would_change_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    scene(dir.path(), "messy.ray", MESSY.as_bytes());
    scene(dir.path(), "tidy.ray", TIDY.as_bytes());
    let output = fmt(&["--check", "messy.ray", "tidy.ray"], dir.path());
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&output.stdout), "messy.ray\n");
    let messy = std::fs::read_to_string(dir.path().join("messy.ray")).unwrap();
    assert_eq!(messy, MESSY);
    assert_eq!(
        fmt(&["--check", "tidy.ray"], dir.path()).status.code(),
        Some(0)
    );
}

#[test]
fn diff_prints_a_unified_diff() {
    let dir = tempfile::tempdir().unwrap();
    scene(dir.path(), "a.ray", MESSY.as_bytes());
    let output = fmt(&["--diff", "a.ray"], dir.path());
    assert_eq!(output.status.code(), Some(1));
    let diff = String::from_utf8_lossy(&output.stdout);
    assert!(
        diff.contains("--- a.ray") && diff.contains("+++ a.ray"),
        "{diff}"
    );
    assert!(
        diff.contains("-fov   45\n") && diff.contains("+fov 45\n"),
        "{diff}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("a.ray")).unwrap(),
        MESSY
    );
}

#[test]
fn standard_input_goes_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .args(["fmt", "-"])
        .current_dir(dir.path())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(MESSY.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success());
    assert_eq!(String::from_utf8_lossy(&output.stdout), TIDY);
}

#[test]
fn indentation_comes_from_raykit_toml() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("raykit.toml"),
        "[format]\nindent-width = 2\n",
    )
    .unwrap();
    let path = scene(dir.path(), "a.ray", MESSY.as_bytes());
    assert!(fmt(&["a.ray"], dir.path()).status.success());
    let text = std::fs::read_to_string(path).unwrap();
    assert_eq!(text, "fov 45\nlist\n  sphere 1 0 0 0\nend\n");
}

#[test]
fn invalid_utf8_bytes_survive() {
    let dir = tempfile::tempdir().unwrap();
    let path = scene(dir.path(), "a.ray", b"/* caf\xe9 ? */  fov   45\n");
    assert!(fmt(&["a.ray"], dir.path()).status.success());
    assert_eq!(std::fs::read(path).unwrap(), b"/* caf\xe9 ? */\nfov 45\n");
}

#[test]
fn a_missing_file_is_an_error_and_others_still_formatted() {
    let dir = tempfile::tempdir().unwrap();
    let path = scene(dir.path(), "a.ray", MESSY.as_bytes());
    let output = fmt(&["missing.ray", "a.ray"], dir.path());
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("missing.ray"));
    assert_eq!(std::fs::read_to_string(path).unwrap(), TIDY);
}

#[test]
fn a_read_only_folder_leaves_the_original_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("locked");
    std::fs::create_dir(&sub).unwrap();
    let path = scene(&sub, "a.ray", MESSY.as_bytes());
    std::fs::set_permissions(&sub, std::fs::Permissions::from_mode(0o555)).unwrap();
    let output = fmt(&["locked/a.ray"], dir.path());
    std::fs::set_permissions(&sub, std::fs::Permissions::from_mode(0o755)).unwrap();
    // Root may write anyway; then the file is simply formatted.
    let text = std::fs::read_to_string(path).unwrap();
    if output.status.code() == Some(2) {
        assert_eq!(text, MESSY);
    } else {
        assert_eq!(text, TIDY);
    }
}

#[test]
fn a_range_formats_only_the_items_it_touches() {
    let dir = tempfile::tempdir().unwrap();
    let text = "fov   45\nlist sphere 1 0 0 0   end\nsphere   1 0 0 0\n";
    let path = scene(dir.path(), "a.ray", text.as_bytes());
    let formatted = |range: &str| {
        scene(dir.path(), "a.ray", text.as_bytes());
        let output = fmt(&["--range", range, "a.ray"], dir.path());
        assert!(output.status.success(), "{range}: {output:?}");
        std::fs::read_to_string(&path).unwrap()
    };
    // The list alone, by lines and columns as ruff writes them.
    assert_eq!(
        formatted("2:1-2:5"),
        "fov   45\nlist\n\tsphere 1 0 0 0\nend\nsphere   1 0 0 0\n"
    );
    // Lines without columns; an open end; an open start.
    assert_eq!(
        formatted("3-4"),
        "fov   45\nlist sphere 1 0 0 0   end\nsphere 1 0 0 0\n"
    );
    assert_eq!(
        formatted("3"),
        "fov   45\nlist sphere 1 0 0 0   end\nsphere 1 0 0 0\n"
    );
    // The end is exclusive: up to line 3 column 1 is lines 1 and 2.
    assert_eq!(
        formatted("-3"),
        "fov 45\nlist\n\tsphere 1 0 0 0\nend\nsphere   1 0 0 0\n"
    );
    // Bad ranges and more than one file are usage errors.
    assert_eq!(
        fmt(&["--range", "0:1", "a.ray"], dir.path()).status.code(),
        Some(2)
    );
    assert_eq!(
        fmt(&["--range", "x", "a.ray"], dir.path()).status.code(),
        Some(2)
    );
    assert_eq!(
        fmt(&["--range", "1", "a.ray", "a.ray"], dir.path())
            .status
            .code(),
        Some(2)
    );
}
