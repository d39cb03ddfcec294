//! `raykit render` as a user runs it: outputs, sizes, limits, stereo, and
//! no file left behind when rendering fails.

#[path = "support/stdin.rs"]
mod stdin;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn raykit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raykit"))
        .arg("render")
        .args(args)
        .output()
        .expect("raykit runs")
}

fn text(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned() + &String::from_utf8_lossy(&output.stderr)
}

struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Dir {
        Dir(tempfile::tempdir().unwrap())
    }

    fn file(&self, name: &str, contents: &str) -> String {
        let path = self.0.path().join(name);
        std::fs::write(&path, contents).unwrap();
        path.display().to_string()
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }

    /// Every file in the folder, to see that nothing temporary is left.
    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.0.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

const SCENE: &str = "eyep 0 -8 0 light 1 point 0 -8 5\nsphere 1 0 0 0\n";

fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let number = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    (number(16), number(20))
}

#[test]
fn renders_a_png_of_the_size_asked() {
    let dir = Dir::new();
    let scene = dir.file("s.ray", SCENE);
    let out = dir.path("out.png");
    let output = raykit(&[&scene, "-o", out.to_str().unwrap(), "--size", "16x8"]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(png_size(&out), (16, 8));
    assert_eq!(dir.names(), ["out.png", "s.ray"]);
}

#[test]
fn a_width_alone_takes_the_screens_aspect() {
    let dir = Dir::new();
    let scene = dir.file("s.ray", &format!("screen 200 100\n{SCENE}"));
    let out = dir.path("out.png");
    let output = raykit(&[
        &scene,
        "-o",
        out.to_str().unwrap(),
        "--width",
        "20",
        "--preview",
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(png_size(&out), (20, 10));
}

#[test]
fn ppm_output_by_extension() {
    let dir = Dir::new();
    let scene = dir.file("s.ray", SCENE);
    let out = dir.path("out.ppm");
    let output = raykit(&[
        &scene,
        "-o",
        out.to_str().unwrap(),
        "--size",
        "4x3",
        "--samples",
        "1",
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"P6\n4 3\n255\n"));
    assert_eq!(bytes.len(), 11 + 4 * 3 * 3);
}

#[test]
fn failures_leave_no_file_and_keep_an_old_one() {
    let dir = Dir::new();
    let scene = dir.file("s.ray", SCENE);
    let out = dir.path("out.png");
    std::fs::write(&out, b"old").unwrap();
    let output = raykit(&[
        &scene,
        "-o",
        out.to_str().unwrap(),
        "--size",
        "100x100",
        "--max-pixels",
        "50",
    ]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(
        text(&output).contains("limit of 50 pixels"),
        "{}",
        text(&output)
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    let broken = dir.file("broken.ray", "sphere 1 0 0\n");
    let output = raykit(&[&broken, "-o", dir.path("new.png").to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(!dir.path("new.png").exists());
    assert_eq!(dir.names(), ["broken.ray", "out.png", "s.ray"]);
}

#[test]
fn stereo_needs_a_separation_and_takes_one_from_the_command_line() {
    let dir = Dir::new();
    let scene = dir.file("s.ray", SCENE);
    let out = dir.path("out.png");
    let out = out.to_str().unwrap();
    let output = raykit(&[&scene, "-o", out, "--size", "8x8", "--eye", "left"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output).contains("eye separation"),
        "{}",
        text(&output)
    );
    // A problem of the options points at no line of the scene.
    assert!(!text(&output).contains("s.ray:1:1"), "{}", text(&output));
    let output = raykit(&[&scene, "-o", out, "--size", "64x64", "--max-pixels", "100"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output).contains("more than the limit of 100 pixels"),
        "{}",
        text(&output)
    );
    assert!(!text(&output).contains("s.ray:1:1"), "{}", text(&output));
    for args in [["--eye", "right"], ["--stereo", "anaglyph"]] {
        let output = raykit(&[
            &scene, "-o", out, "--size", "8x8", "--eyesep", "0.5", args[0], args[1],
        ]);
        assert!(output.status.success(), "{}", text(&output));
    }
}

#[test]
fn outfile_is_used_only_when_asked() {
    let dir = Dir::new();
    let target = dir.path("from-scene.png");
    let scene = dir.file("s.ray", &format!("outfile from-scene.png\n{SCENE}"));
    // As rayshade, the name is taken from the working directory.
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_raykit"))
            .arg("render")
            .args(args)
            .current_dir(dir.0.path())
            .output()
            .unwrap()
    };
    let output = run(&[&scene, "--size", "4x4"]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(!target.exists());
    let output = run(&[&scene, "--size", "4x4", "--honor-outfile"]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(target.exists());
}

#[test]
fn defines_reach_the_scene_being_rendered() {
    let dir = Dir::new();
    // The heightfield's file is read only when the scene is drawn, so the
    // render fails exactly when `-D BIG` reached the preprocessor.
    let scene = dir.file(
        "s.ray",
        "#ifdef BIG\nheightfield nowhere.hf\n#endif\nsphere 1 0 0 0\n",
    );
    let out = dir.path("out.png");
    let render = |defines: &[&str]| {
        let out = out.to_str().unwrap();
        raykit(&[&[scene.as_str(), "-o", out, "--size", "4x4"], defines].concat())
    };
    let output = render(&["-D", "BIG"]);
    assert!(!output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("cannot find the heightfield `nowhere.hf`"),
        "{}",
        text(&output)
    );
    let output = render(&[]);
    assert!(output.status.success(), "{}", text(&output));
}

#[test]
fn the_programs_eye_is_the_default_and_the_guides_is_asked_for() {
    let dir = Dir::new();
    // Without eyep: the Guide's eye at y = -8 sees a sphere of radius 3
    // fill more of the picture than rayshade 4.0's at y = -10.
    let scene = dir.file(
        "s.ray",
        "light 1 directional 0 -1 0\nsurface w ambient 1 1 1\nsphere w 3 0 0 0\n",
    );
    let runs: [&[&str]; 4] = [
        &[],
        &["--convention", "rayshade4"],
        &["--convention", "guide"],
        &["--compat", "guide"],
    ];
    let mut coverage = Vec::new();
    for (n, flags) in runs.iter().enumerate() {
        let out = dir.path(&format!("{n}.ppm"));
        let mut args = vec![
            scene.as_str(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "32x32",
            "--samples",
            "1",
        ];
        args.extend_from_slice(flags);
        let output = raykit(&args);
        assert!(output.status.success(), "{}", text(&output));
        let warned = String::from_utf8_lossy(&output.stderr).contains("`--compat` is deprecated");
        assert_eq!(
            warned,
            flags.contains(&"--compat"),
            "{flags:?}: {}",
            text(&output)
        );
        let bytes = std::fs::read(&out).unwrap();
        coverage.push(bytes[13..].iter().filter(|b| **b > 128).count());
    }
    assert_eq!(coverage[0], coverage[1], "{coverage:?}");
    assert!(coverage[2] > coverage[0], "{coverage:?}");
    assert_eq!(coverage[3], coverage[2], "{coverage:?}");
}

#[test]
fn a_scene_on_standard_input_renders_to_standard_output() {
    let dir = Dir::new();
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_raykit"));
    command
        .args(["render", "-", "-o", "-", "--size", "8x8"])
        .args(["--stdin-filename", "mine.ray"])
        .current_dir(dir.path(""));
    let output = stdin::run_with_stdin(&mut command, SCENE.as_bytes());
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(&output.stdout[..8], b"\x89PNG\r\n\x1a\n");
    // A broken scene on standard input is reported under the name given.
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_raykit"));
    command.args(["render", "-", "-o", "-", "--stdin-filename", "mine.ray"]);
    let output = stdin::run_with_stdin(&mut command, b"sphere 1 0 0\n");
    assert!(!output.status.success());
    assert!(text(&output).contains("mine.ray:1:1"), "{}", text(&output));
    assert!(output.stdout.is_empty());
}

#[test]
fn the_output_format_follows_the_name_and_bad_outputs_exit_2() {
    let dir = Dir::new();
    let scene = dir.file("s.ray", SCENE);
    let render = |output: &str, extra: &[&str]| {
        let mut args = vec![scene.as_str(), "-o", output, "--size", "8x8"];
        args.extend_from_slice(extra);
        raykit(&args)
    };
    for (name, magic) in [
        ("a.png", &b"\x89PNG"[..]),
        ("a.jpg", &b"\xff\xd8\xff"[..]),
        ("a.JPEG", &b"\xff\xd8\xff"[..]),
        ("a.bmp", &b"BM"[..]),
        ("a.ppm", &b"P6"[..]),
    ] {
        let path = dir.path(name);
        let output = render(path.to_str().unwrap(), &[]);
        assert!(output.status.success(), "{name}: {}", text(&output));
        assert!(std::fs::read(&path).unwrap().starts_with(magic), "{name}");
    }
    // Any other name: exit 2, the formats listed, nothing written.
    let tga = dir.path("a.tga");
    let output = render(tga.to_str().unwrap(), &[]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(text(&output).contains("PNG (.png), PPM (.ppm), JPEG (.jpg, .jpeg) and BMP (.bmp)"));
    assert!(!tga.exists());
    // An output that cannot be written: exit 2, naming the target.
    let output = render("/no/such/folder/a.png", &[]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(
        text(&output).contains("cannot write /no/such/folder/a.png"),
        "{}",
        text(&output)
    );
    // --samples outside 1..=32 is refused with its range.
    let output = render(dir.path("b.png").to_str().unwrap(), &["--samples", "0"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output).contains("1..=32"), "{}", text(&output));
    // A frame past the scene's last is rendered, with a warning.
    let output = render(dir.path("c.png").to_str().unwrap(), &["--frame", "3"]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("warning: frame 3 is past the scene's last, 0"),
        "{}",
        text(&output)
    );
}

#[test]
fn one_progress_bar_that_only_grows_on_a_terminal() {
    // `script` gives the render a terminal for its standard error.
    let Ok(found) = std::process::Command::new("script")
        .arg("--version")
        .output()
    else {
        eprintln!("skipped: no `script` (util-linux) for a terminal");
        return;
    };
    assert!(found.status.success());
    let dir = Dir::new();
    let scene = dir.file(
        "s.ray",
        "eyep 0 -8 0 light 1 point 0 -8 5\nsphere 1 0 0 0\neyesep 0.3\n",
    );
    let out = dir.path("out.png");
    let command = format!(
        "{} render {scene} -o {} --size 160x160 --stereo anaglyph",
        env!("CARGO_BIN_EXE_raykit"),
        out.display()
    );
    let output = std::process::Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", text(&output));
    let shown = String::from_utf8_lossy(&output.stdout).replace('\r', "\n");
    let percents: Vec<u32> = shown
        .lines()
        .filter_map(|line| {
            line.split("% of the rows")
                .next()?
                .split_whitespace()
                .last()?
                .parse()
                .ok()
        })
        .collect();
    assert!(percents.len() > 3, "{shown}");
    // Both eyes of the anaglyph on one bar, which never goes back.
    assert!(percents.windows(2).all(|w| w[0] <= w[1]), "{percents:?}");
}
