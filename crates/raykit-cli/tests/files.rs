//! What raykit does to files, driving the real binary: `fmt` and
//! `check --fix` replace files atomically, keep their permissions, never
//! write a file that did not change, refuse read-only files and folders
//! with the path and go on with the rest, and leave every file old or new
//! when killed; `render` writes only its output. Also: the `[limits]` of
//! `raykit.toml`, each named with its key when hit.

use std::collections::BTreeSet;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

const MESSY: &str = "fov   45\nlist sphere 1 0 0 0   end\n";
const TIDY: &str = "fov 45\nlist\n\tsphere 1 0 0 0\nend\n";
/// A scene whose only safe fix writes out the default eye.
const FIXABLE: &str = "light 1 point 0 0 9\nsphere 1 0 0 0\n";
const FIXED: &str = "eyep 0 -10 0\nlight 1 point 0 0 9\nsphere 1 0 0 0\n";

fn raykit(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raykit"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn names_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn set_mode(path: &Path, mode: u32) {
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

fn mode_of(path: &Path) -> u32 {
    std::fs::metadata(path).unwrap().permissions().mode() & 0o7777
}

#[test]
fn fmt_and_fix_replace_files_keeping_their_mode() {
    let dir = tempfile::tempdir().unwrap();
    let messy = write(dir.path(), "messy.ray", MESSY);
    let fixable = write(dir.path(), "fixable.ray", FIXABLE);
    set_mode(&messy, 0o751);
    set_mode(&fixable, 0o604);
    let inode_before = std::fs::metadata(&messy).unwrap().ino();

    let output = raykit(&["fmt", "messy.ray"], dir.path());
    assert!(output.status.success(), "{}", stderr(&output));
    let output = raykit(&["check", "--fix", "fixable.ray"], dir.path());
    assert!(
        String::from_utf8_lossy(&output.stdout).contains("fixed"),
        "{output:?}"
    );

    assert_eq!(std::fs::read_to_string(&messy).unwrap(), TIDY);
    assert_eq!(std::fs::read_to_string(&fixable).unwrap(), FIXED);
    assert_eq!(mode_of(&messy), 0o751);
    assert_eq!(mode_of(&fixable), 0o604);
    // A new inode: the file was renamed into place, not rewritten in it.
    assert_ne!(std::fs::metadata(&messy).unwrap().ino(), inode_before);
    assert_eq!(
        names_in(dir.path()),
        BTreeSet::from(["fixable.ray".to_owned(), "messy.ray".to_owned()]),
        "no temporary file is left"
    );
}

#[test]
fn files_that_do_not_change_are_not_written() {
    let dir = tempfile::tempdir().unwrap();
    // Both formatted; the second has nothing to fix either.
    let tidy = write(dir.path(), "tidy.ray", TIDY);
    let clean = write(dir.path(), "clean.ray", FIXED);
    let long_ago = SystemTime::UNIX_EPOCH + Duration::from_secs(1_000_000_000);
    for path in [&tidy, &clean] {
        let file = std::fs::File::options().write(true).open(path).unwrap();
        file.set_modified(long_ago).unwrap();
    }
    let stamp = |path: &Path| {
        let metadata = std::fs::metadata(path).unwrap();
        (metadata.ino(), metadata.modified().unwrap())
    };
    let before = [stamp(&tidy), stamp(&clean)];

    assert!(raykit(&["fmt", "."], dir.path()).status.success());
    assert!(raykit(&["check", "--fix", "clean.ray"], dir.path())
        .status
        .success());

    assert_eq!([stamp(&tidy), stamp(&clean)], before);
    assert_eq!(before[0].1, long_ago);
}

#[test]
fn a_read_only_file_is_an_error_with_its_path_and_the_rest_are_done() {
    let dir = tempfile::tempdir().unwrap();
    for (command, before, after) in [("fmt", MESSY, TIDY), ("check", FIXABLE, FIXED)] {
        let first = write(dir.path(), "a.ray", before);
        let locked = write(dir.path(), "b.ray", before);
        let last = write(dir.path(), "c.ray", before);
        // The mode alone refuses the write, for root as for anyone.
        set_mode(&locked, 0o444);
        let args: &[&str] = match command {
            "fmt" => &["fmt", "a.ray", "b.ray", "c.ray"],
            _ => &["check", "--fix", "a.ray", "b.ray", "c.ray"],
        };
        let output = raykit(args, dir.path());
        let said = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{command}: {said}");
        assert!(
            said.contains("cannot write b.ray") && said.contains("read-only"),
            "{command}: {said}"
        );
        assert_eq!(std::fs::read_to_string(&locked).unwrap(), before);
        assert_eq!(mode_of(&locked), 0o444);
        assert_eq!(std::fs::read_to_string(&first).unwrap(), after, "{command}");
        assert_eq!(std::fs::read_to_string(&last).unwrap(), after, "{command}");
        std::fs::remove_file(&locked).unwrap();
    }
}

/// Makes `dir` refuse new entries: `chmod 555` for a user, `chattr +i`
/// for root (whom no mode stops). `None` when neither works.
fn lock_folder(dir: &Path) -> Option<FolderLock> {
    set_mode(dir, 0o555);
    let probe = dir.join(".probe");
    if std::fs::write(&probe, "").is_err() {
        return Some(FolderLock::Mode(dir.to_path_buf()));
    }
    std::fs::remove_file(&probe).unwrap();
    let immutable = Command::new("chattr")
        .arg("+i")
        .arg(dir)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|status| status.success());
    if immutable && std::fs::write(&probe, "").is_err() {
        return Some(FolderLock::Immutable(dir.to_path_buf()));
    }
    set_mode(dir, 0o755);
    None
}

enum FolderLock {
    Mode(PathBuf),
    Immutable(PathBuf),
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let dir = match self {
            FolderLock::Mode(dir) => dir,
            FolderLock::Immutable(dir) => {
                let _ = Command::new("chattr").arg("-i").arg(&*dir).status();
                dir
            }
        };
        set_mode(dir, 0o755);
    }
}

#[test]
fn a_read_only_folder_is_an_error_with_the_path_and_the_rest_are_done() {
    let dir = tempfile::tempdir().unwrap();
    let locked_dir = dir.path().join("locked");
    let open_dir = dir.path().join("open");
    std::fs::create_dir(&locked_dir).unwrap();
    std::fs::create_dir(&open_dir).unwrap();
    let locked = write(&locked_dir, "a.ray", MESSY);
    let open = write(&open_dir, "a.ray", MESSY);
    let Some(lock) = lock_folder(&locked_dir) else {
        eprintln!(
            "skipped: running as root and `chattr +i` is not available here, so no folder can be made read-only"
        );
        return;
    };
    let output = raykit(&["fmt", "locked", "open"], dir.path());
    let names_after = names_in(&locked_dir);
    drop(lock);
    let said = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{said}");
    assert!(said.contains("cannot write locked/a.ray"), "{said}");
    assert_eq!(std::fs::read_to_string(&locked).unwrap(), MESSY);
    assert_eq!(names_after, BTreeSet::from(["a.ray".to_owned()]));
    assert_eq!(std::fs::read_to_string(&open).unwrap(), TIDY);
}

/// Scenes long enough that formatting 300 of them takes a while.
fn messy_scene(i: usize) -> String {
    (0..50)
        .map(|j| format!("list sphere   1 {i} {j} 0   end /* {j} */\n"))
        .collect()
}

fn fill(dir: &Path, count: usize) {
    for i in 0..count {
        write(dir, &format!("s{i:03}.ray"), &messy_scene(i));
    }
}

/// Runs `args` over a fresh folder of `count` scenes, sends `signal` after
/// `delay`, and checks that every scene is either as written or as
/// `expected` has it; returns the names of stray files and how many
/// scenes had been rewritten.
fn interrupt(
    args: &[&str],
    count: usize,
    expected: &dyn Fn(usize) -> String,
    signal: libc::c_int,
    delay: Duration,
) -> (Vec<String>, usize) {
    let dir = tempfile::tempdir().unwrap();
    fill(dir.path(), count);
    let mut child = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .args(args)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(delay);
    // SAFETY: the pid is our own child, not yet waited for.
    unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    child.wait().unwrap();
    let mut strays = Vec::new();
    let mut rewritten = 0;
    for name in names_in(dir.path()) {
        let Some(i) = name
            .strip_prefix('s')
            .and_then(|rest| rest.strip_suffix(".ray"))
            .and_then(|number| number.parse::<usize>().ok())
        else {
            strays.push(name);
            continue;
        };
        let text = std::fs::read_to_string(dir.path().join(&name)).unwrap();
        if text == expected(i) && text != messy_scene(i) {
            rewritten += 1;
        } else {
            assert_eq!(text, messy_scene(i), "{name} is neither old nor new");
        }
    }
    (strays, rewritten)
}

/// How each scene of [`fill`] comes out of `args`, and how long that
/// takes: the command run to the end on a folder of its own.
fn finished_run(args: &[&str], count: usize) -> (Vec<String>, Duration) {
    let dir = tempfile::tempdir().unwrap();
    fill(dir.path(), count);
    let started = Instant::now();
    let output = raykit(args, dir.path());
    let took = started.elapsed();
    assert!(output.status.code().is_some(), "{output:?}");
    let texts = (0..count)
        .map(|i| std::fs::read_to_string(dir.path().join(format!("s{i:03}.ray"))).unwrap())
        .collect();
    (texts, took)
}

#[test]
fn interrupted_runs_leave_every_file_old_or_new() {
    const SCENES: usize = 300;
    for args in [&["fmt", "."][..], &["check", "--fix", "."][..]] {
        let (finished, took) = finished_run(args, SCENES);
        assert!(finished
            .iter()
            .enumerate()
            .all(|(i, text)| *text != messy_scene(i)));
        let expected = |i: usize| finished[i].clone();
        for signal in [libc::SIGINT, libc::SIGKILL] {
            for step in 1..=3 {
                let delay = took * step / 4;
                let (strays, rewritten) = interrupt(args, SCENES, &expected, signal, delay);
                eprintln!(
                    "{args:?}, signal {signal} after {delay:?}: {rewritten} of {SCENES} rewritten"
                );
                if signal == libc::SIGINT {
                    assert!(strays.is_empty(), "left after SIGINT: {strays:?}");
                } else {
                    // SIGKILL cannot be caught: a temporary file may stay,
                    // but only one of ours.
                    assert!(
                        strays.iter().all(|name| name.ends_with(".raykit-tmp")),
                        "{strays:?}"
                    );
                }
            }
        }
    }
}

/// A scene with an `outfile`, cheap to draw small.
const WITH_OUTFILE: &str = "eyep 0 -10 0\nlookp 0 0 0\nlight 1 point 0 -10 10\n\
surface s diffuse .8 .8 .8 reflect .5\nsphere s 1 0 0 0\nsphere s 1 2 0 0\noutfile named.png\n";

#[test]
fn render_writes_only_the_output_path() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "scene.ray", WITH_OUTFILE);
    let output = raykit(
        &["render", "scene.ray", "-o", "out.png", "--size", "8x8"],
        dir.path(),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        names_in(dir.path()),
        BTreeSet::from(["out.png".to_owned(), "scene.ray".to_owned()])
    );
    std::fs::remove_file(dir.path().join("out.png")).unwrap();
    let output = raykit(
        &["render", "scene.ray", "--honor-outfile", "--size", "8x8"],
        dir.path(),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        names_in(dir.path()),
        BTreeSet::from(["named.png".to_owned(), "scene.ray".to_owned()])
    );
    assert_eq!(mode_of(&dir.path().join("named.png")) & 0o600, 0o600);
}

#[test]
fn the_render_time_limit_stops_the_render_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "scene.ray", WITH_OUTFILE);
    let slow = [
        "render",
        "scene.ray",
        "-o",
        "out.png",
        "--size",
        "3000x3000",
    ];
    write(dir.path(), "raykit.toml", "[limits]\nrender-time = 0.2\n");
    let from_config = raykit(&slow, dir.path());
    write(dir.path(), "raykit.toml", "");
    let from_flag = raykit(&[&slow[..], &["--timeout", "0.1"]].concat(), dir.path());
    for (output, seconds) in [(from_config, "0.2"), (from_flag, "0.1")] {
        let said = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{said}");
        assert!(
            said.contains(&format!("the render time limit ({seconds} s, `--timeout` or `limits.render-time` in raykit.toml) was reached; nothing written")),
            "{said}"
        );
    }
    assert_eq!(
        names_in(dir.path()),
        BTreeSet::from(["raykit.toml".to_owned(), "scene.ray".to_owned()])
    );
    let refused = raykit(&[&slow[..], &["--timeout", "0"]].concat(), dir.path());
    assert_eq!(refused.status.code(), Some(2));
    assert!(stderr(&refused).contains("not a positive number of seconds"));
}

#[test]
fn each_limit_is_set_in_raykit_toml_and_named_when_hit() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "deep.ray", "#include \"mid.ray\"\n");
    write(dir.path(), "mid.ray", "#include \"leaf.ray\"\n");
    write(dir.path(), "leaf.ray", "sphere 1 0 0 0\n");
    write(
        dir.path(),
        "macros.ray",
        "#define S sphere 1 0 0 0\nS S S S S S S S\n",
    );
    write(dir.path(), "big.ray", &"sphere 1 0 0 0\n".repeat(100));
    write(dir.path(), "includes-big.ray", "#include \"big.ray\"\n");
    write(
        dir.path(),
        "nested.ray",
        "list list list sphere 1 0 0 0 end end end\n",
    );
    for (limits, scene, said) in [
        (
            "include-depth = 1",
            "deep.ray",
            "the limit is `limits.include-depth` in raykit.toml",
        ),
        (
            "expansion-tokens = 20",
            "macros.ray",
            "the limit is `limits.expansion-tokens` in raykit.toml",
        ),
        (
            "file-size = 1000",
            "includes-big.ray",
            "the limit is `limits.file-size` in raykit.toml",
        ),
        (
            "file-size = 1000",
            "big.ray",
            "big.ray is 1500 bytes, more than the file size limit (1000 bytes, `limits.file-size` in raykit.toml); it is not read",
        ),
        (
            "nesting-depth = 2",
            "nested.ray",
            "nesting depth limit (2, `limits.nesting-depth` in raykit.toml)",
        ),
    ] {
        write(dir.path(), "raykit.toml", &format!("[limits]\n{limits}\n"));
        let output = raykit(&["check", "--color", "never", scene], dir.path());
        let report = format!("{}{}", String::from_utf8_lossy(&output.stdout), stderr(&output));
        assert_ne!(output.status.code(), Some(0), "{limits}: {report}");
        assert!(report.contains(said), "{limits}: {report}");
        // With the defaults the same scene is fine.
        write(dir.path(), "raykit.toml", "");
        let output = raykit(&["check", scene], dir.path());
        assert_ne!(output.status.code(), Some(2), "{scene}: {output:?}");
        assert!(!stderr(&output).contains("limit"), "{scene}: {output:?}");
    }
    write(dir.path(), "scene.ray", WITH_OUTFILE);
    write(dir.path(), "raykit.toml", "[limits]\nmax-pixels = 100\n");
    let render = ["render", "scene.ray", "-o", "out.png", "--size", "20x20"];
    let output = raykit(&render, dir.path());
    let said = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{said}");
    assert!(said.contains("more than the limit of 100 pixels"), "{said}");
    assert!(
        said.contains("the limit is --max-pixels or `limits.max-pixels` in raykit.toml"),
        "{said}"
    );
    // The flag wins over the file.
    let output = raykit(
        &[&render[..], &["--max-pixels", "400"]].concat(),
        dir.path(),
    );
    assert!(output.status.success(), "{}", stderr(&output));
}

#[test]
fn an_unknown_limit_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "scene.ray", FIXED);
    write(dir.path(), "raykit.toml", "[limits]\ninclude-dept = 3\n");
    for command in [&["check", "scene.ray"][..], &["fmt", "scene.ray"][..]] {
        let output = raykit(command, dir.path());
        assert_eq!(output.status.code(), Some(2), "{output:?}");
        assert!(stderr(&output).contains("include-dept"), "{output:?}");
    }
}

#[test]
fn standard_input_is_read_up_to_the_file_size_limit() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "raykit.toml", "[limits]\nfile-size = 1000\n");
    let scene = "sphere 1 0 0 0\n".repeat(100);
    for command in [&["check", "-"][..], &["fmt", "-"][..]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_raykit"))
            .args(command)
            .current_dir(dir.path())
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut input = child.stdin.take().unwrap();
        // The reader stops at the limit, so the rest may meet a closed pipe.
        let _ = std::io::Write::write_all(&mut input, scene.as_bytes());
        drop(input);
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(2), "{command:?}: {output:?}");
        assert!(
            stderr(&output).contains(
                "standard input is larger than the file size limit (1000 bytes, `limits.file-size` in raykit.toml)"
            ),
            "{command:?}: {output:?}"
        );
    }
}

/// Runs raykit in `dir` with `input` on standard input.
fn raykit_with_input(args: &[&str], dir: &Path, input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // raykit reads all of its input before it writes anything.
    std::io::Write::write_all(&mut child.stdin.take().unwrap(), input).unwrap();
    child.wait_with_output().unwrap()
}

/// A scene file of 1 MiB or more is mapped instead of read: `check` and
/// `fmt` make of it what they make of the same bytes read from standard
/// input, a Latin-1 byte included.
#[test]
fn a_large_scene_file_is_taken_as_its_bytes_on_standard_input() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene =
        b"/* caf\xe9 */\nlight 1 point 0 0 9\nsurface red diffuse 1 0 0\nlist\n".to_vec();
    let spheres = 42_000;
    for i in 0..spheres {
        scene.extend(format!("sphere   red 0.4 {i} 0 0\n").bytes());
    }
    scene.extend(b"sphere blu 1 0 0 0\nend\n");
    assert!(scene.len() >= 1 << 20, "{} bytes", scene.len());
    std::fs::write(dir.path().join("big.ray"), &scene).unwrap();

    let from_file = raykit(&["check", "big.ray"], dir.path());
    assert_eq!(from_file.status.code(), Some(1), "{from_file:?}");
    let report = String::from_utf8_lossy(&from_file.stdout);
    assert!(report.contains("big.ray:1:7"), "the Latin-1 byte: {report}");
    let undefined_at = format!("big.ray:{}:8", spheres + 5);
    assert!(report.contains(&undefined_at), "`blu`: {report}");
    let from_stdin = raykit_with_input(&["check", "-"], dir.path(), &scene);
    let stdin_report = String::from_utf8_lossy(&from_stdin.stdout);
    assert_eq!(report, stdin_report.replace("<stdin>", "big.ray"));

    let formatted = raykit_with_input(&["fmt", "-"], dir.path(), &scene);
    assert_eq!(formatted.status.code(), Some(0), "{formatted:?}");
    assert!(
        formatted.stdout.len() < scene.len(),
        "fmt - tidies the spaces"
    );
    let in_place = raykit(&["fmt", "big.ray"], dir.path());
    assert_eq!(in_place.status.code(), Some(0), "{in_place:?}");
    assert_eq!(
        std::fs::read(dir.path().join("big.ray")).unwrap(),
        formatted.stdout
    );
}

/// A mapped scene file cut short while it is checked ends the check with
/// a message and exit status 2, never with a signal.
#[test]
fn a_large_scene_file_cut_short_while_checked_is_an_error_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.ray");
    let scene =
        "light 1 point 0 0 9\nlist\n".to_owned() + &"sphere 1 0 0 0\n".repeat(200_000) + "end\n";
    let mut cut_while_read = 0;
    for delay_ms in [100, 50, 200, 25, 400] {
        std::fs::write(&path, &scene).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_raykit"))
            .args(["check", "big.ray"])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .unwrap()
            .set_len(0)
            .unwrap();
        let output = child.wait_with_output().unwrap();
        let code = output.status.code();
        assert!(code.is_some(), "ended by a signal: {output:?}");
        if code == Some(2) {
            assert!(
                stderr(&output).contains("a scene file was cut short"),
                "{output:?}"
            );
            cut_while_read += 1;
        }
    }
    assert!(
        cut_while_read > 0,
        "no run was cut short while it read the file"
    );
}
