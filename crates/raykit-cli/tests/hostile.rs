//! Hostile and broken input, run through the real `raykit` binary: each
//! case ends with a clear error that names the problem (or the limit) at
//! its file, line and column, or with a bounded result; none crashes,
//! hangs or eats the machine. The inputs are generated here, into a
//! temporary folder, so no large file is committed.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A run that takes longer than this has hung: the guard kills it and
/// fails the test instead of blocking the suite. It is far above any
/// honest run, even of the debug binary on a loaded machine; it is a hang
/// detector, not a speed target.
const HANG_GUARD: Duration = Duration::from_secs(600);

/// Peak memory no run may reach: a few times the largest input (100 MB),
/// far below what the machine has.
const MEMORY_CEILING_KIB: i64 = 4 << 20;

/// What a finished run left behind.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    peak_memory_kib: i64,
}

impl Run {
    fn text(&self) -> String {
        format!("{}{}", self.stdout, self.stderr)
    }

    /// The report, shortened for an assertion message.
    fn excerpt(&self) -> String {
        let text = self.text();
        let mut end = text.len().min(4_000);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        text[..end].to_owned()
    }

    fn assert_exit(&self, expected: i32) {
        assert_eq!(self.code, Some(expected), "{}", self.excerpt());
    }

    fn assert_says(&self, expected: &str) {
        assert!(
            self.text().contains(expected),
            "expected {expected:?} in:\n{}",
            self.excerpt()
        );
    }
}

/// A folder of generated inputs.
struct Scenes(tempfile::TempDir);

impl Scenes {
    fn new() -> Scenes {
        Scenes(tempfile::tempdir().unwrap())
    }

    fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> &Self {
        std::fs::write(self.path(name), contents).unwrap();
        self
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }

    /// Runs `raykit ARGS` in this folder, output captured to files (so a
    /// flood of output cannot block it), its peak memory measured.
    // The child is reaped by `wait4` (which also reports its peak memory),
    // not by `Child::wait`, which clippy cannot see.
    #[allow(clippy::zombie_processes)]
    fn raykit(&self, args: &[&str]) -> Run {
        let stdout_path = self.path("raykit.stdout");
        let stderr_path = self.path("raykit.stderr");
        let mut child = Command::new(env!("CARGO_BIN_EXE_raykit"))
            .args(args)
            .current_dir(self.0.path())
            .stdin(Stdio::null())
            .stdout(std::fs::File::create(&stdout_path).unwrap())
            .stderr(std::fs::File::create(&stderr_path).unwrap())
            .spawn()
            .expect("raykit starts");
        let started = Instant::now();
        let pid = child.id() as libc::pid_t;
        let (status, usage) = loop {
            let mut status = 0;
            // SAFETY: an all-zero rusage is a valid value for wait4 to fill.
            let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
            // SAFETY: waits only for our own child, with valid out-pointers.
            let done = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
            if done == pid {
                break (status, usage);
            }
            if started.elapsed() > HANG_GUARD {
                let _ = child.kill();
                let _ = child.wait();
                panic!("raykit {args:?} did not finish within {HANG_GUARD:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
        let read =
            |path: &Path| String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned();
        let run = Run {
            code,
            stdout: read(&stdout_path),
            stderr: read(&stderr_path),
            peak_memory_kib: usage.ru_maxrss,
        };
        assert!(
            libc::WIFEXITED(status),
            "raykit {args:?} was killed by signal {} (a crash):\n{}",
            libc::WTERMSIG(status),
            run.excerpt()
        );
        assert!(
            run.peak_memory_kib < MEMORY_CEILING_KIB,
            "raykit {args:?} took {} KiB",
            run.peak_memory_kib
        );
        run
    }

    fn check(&self, scene: &str) -> Run {
        self.raykit(&["check", "--color=never", scene])
    }

    /// Renders `scene` at a thumbnail's size.
    fn render(&self, scene: &str, extra: &[&str]) -> Run {
        let mut args = vec!["render", scene, "-o", "out.png", "--size", "4x4"];
        args.extend_from_slice(extra);
        self.raykit(&args)
    }
}

/// A light and an eye, so that the lint rules about them stay quiet.
const STAGE: &str = "eyep 0 -8 0\nlight 1 point 0 -8 5\n";

#[test]
fn nested_lists_stop_at_the_nesting_limit() {
    let depth = 100_000;
    let scene = format!(
        "{STAGE}{}sphere 1 0 0 0\n{}",
        "list\n".repeat(depth),
        "end\n".repeat(depth)
    );
    let run = Scenes::new().write("lists.ray", scene).check("lists.ray");
    run.assert_exit(1);
    run.assert_says("[nesting-too-deep] Error: objects are nested more than the nesting depth limit (10000, `limits.nesting-depth` in raykit.toml)");
    // The world is the first level, and line 3 opens the first list: the
    // 10,000th list, on line 10,002, is the first one too deep.
    run.assert_says("lists.ray:10002:1");
}

#[test]
fn nested_parentheses_stop_at_the_expression_depth_limit() {
    let depth = 100_000;
    let scene = format!(
        "{STAGE}sphere {}1{} 0 0 0\n",
        "(".repeat(depth),
        ")".repeat(depth)
    );
    let run = Scenes::new().write("parens.ray", scene).check("parens.ray");
    run.assert_exit(1);
    run.assert_says(
        "[syntax] Error: this expression nests more than 256 deep, the most raykit reads",
    );
}

#[test]
fn an_exponential_macro_stops_at_the_expansion_budget() {
    // Each macro is two of the one before: L40 would be 2^40 tokens.
    let mut scene = format!("{STAGE}#define L0 1\n");
    for level in 1..=40 {
        scene += &format!("#define L{level} L{0} L{0}\n", level - 1);
    }
    scene += "sphere L40 0 0 0\n";
    let run = Scenes::new().write("laughs.ray", scene).check("laughs.ray");
    run.assert_exit(1);
    run.assert_says("[expansion-limit] Error");
    run.assert_says("the expansion-tokens limit");
    run.assert_says("laughs.ray:44:8");
}

#[test]
fn a_file_that_includes_itself_is_a_cycle() {
    let scenes = Scenes::new();
    scenes.write(
        "self.ray",
        format!("{STAGE}#include \"self.ray\"\nsphere 1 0 0 0\n"),
    );
    let run = scenes.check("self.ray");
    run.assert_exit(1);
    run.assert_says("[include-cycle] Error: `self.ray` includes itself");
    run.assert_says("self.ray:3:11");
}

#[test]
fn a_thousand_deep_include_chain_stops_at_the_depth_limit() {
    let scenes = Scenes::new();
    for link in 0..1_000 {
        scenes.write(
            &format!("chain{link}.ray"),
            format!("#include \"chain{}.ray\"\n", link + 1),
        );
    }
    scenes.write("chain1000.ray", format!("{STAGE}sphere 1 0 0 0\n"));
    let run = scenes.check("chain0.ray");
    run.assert_exit(1);
    run.assert_says(
        "[include-depth] Error: includes nest more than 64 deep (the include-depth limit)",
    );
    run.assert_says("chain64.ray:1:11");
    assert!(!run.text().contains("chain66.ray"), "{}", run.excerpt());
}

#[test]
fn a_100_mb_line_is_reported_in_a_few_lines() {
    let filler = "x".repeat(100_000_000);
    let scene = format!("{STAGE}sphere 1 0 0 0 /* {filler} */ bogus 1\n");
    let column = scene.lines().nth(2).unwrap().find("bogus").unwrap() + 1;
    let run = Scenes::new().write("long.ray", scene).check("long.ray");
    run.assert_exit(1);
    run.assert_says("found the name `bogus`");
    run.assert_says(&format!("long.ray:3:{column}"));
    assert!(
        run.text().len() < 10_000,
        "the report is {} bytes",
        run.text().len()
    );
}

#[test]
fn a_million_numbers_in_one_polygon_are_read() {
    let vertices: Vec<String> = (0..333_334)
        .map(|i| format!("{} {} 0", i % 1000, i / 1000))
        .collect();
    let scene = format!("{STAGE}polygon {}\n", vertices.join(" "));
    let run = Scenes::new()
        .write("polygon.ray", scene)
        .check("polygon.ray");
    run.assert_exit(0);
    run.assert_says("0 errors");
}

/// Items with `#` where each number goes; a test puts a non-finite
/// number in each position in turn, the others being `1`.
const NUMERIC_POSITIONS: &[&str] = &[
    "eyep # # #",
    "lookp # # #",
    "up # # #",
    "fov # #",
    "aperture #",
    "focaldist #",
    "eyesep #",
    "shutter #",
    "framelength #",
    "screen # #",
    "window # # # #",
    "crop # # # #",
    "maxdepth #",
    "sample #",
    "contrast # # #",
    "cutoff #",
    "background # # #",
    "light # point # # #",
    "light # directional # # #",
    "light # extended # # # #",
    "surface s@ ambient # # # diffuse # # # specular # # # specpow # reflect # transp # index #",
    "sphere # # # #",
    "box # # # # # #",
    "plane # # # # # #",
    "disc # # # # # # #",
    "cylinder # # # # # # #",
    "cone # # # # # # # #",
    "torus # # # # # # # #",
    "triangle # # # # # # # # #",
    "polygon # # # # # # # # #",
    "blob # # # # # #",
    "sphere 1 0 0 0 translate # # #",
    "sphere 1 0 0 0 rotate # # # #",
    "sphere 1 0 0 0 scale # # #",
    "define v@ #",
];

/// Every number in every item may be infinite or not a number: `1e400`
/// overflows, and `(1/0)` and `(0/0)` compute them. Each one must be
/// reported where it is written, never passed on silently.
#[test]
fn non_finite_numbers_are_reported_where_they_are_written() {
    let mut scene = String::new();
    let mut expected = Vec::new();
    for spelling in ["1e400", "(1/0)", "(0/0)"] {
        for template in NUMERIC_POSITIONS {
            let slots = template.matches('#').count();
            for slot in 0..slots {
                let line = expected.len() + 1;
                let mut text = String::new();
                let mut column = 0;
                for (index, part) in template
                    .replace('@', &line.to_string())
                    .split('#')
                    .enumerate()
                {
                    text += part;
                    if index < slots {
                        if index == slot {
                            column = text.chars().count() + 1;
                            text += spelling;
                        } else {
                            text += "1";
                        }
                    }
                }
                scene += &text;
                scene.push('\n');
                expected.push((line, column, text));
            }
        }
    }
    let run = Scenes::new()
        .write("numbers.ray", &scene)
        .check("numbers.ray");
    run.assert_exit(1);
    let report = run.text();
    let missing: Vec<&String> = expected
        .iter()
        .filter(|(line, column, _)| !report.contains(&format!("numbers.ray:{line}:{column} ")))
        .map(|(_, _, text)| text)
        .collect();
    assert!(
        missing.is_empty(),
        "no report at the number in {missing:#?}"
    );
    run.assert_says("this number is infinite");
    run.assert_says("this number is not a number");
}

#[test]
fn a_screen_of_a_million_squared_is_refused_by_the_renderer() {
    let scenes = Scenes::new();
    scenes.write(
        "huge.ray",
        format!("{STAGE}screen 1000000 1000000\nsphere 1 0 0 0\n"),
    );
    let run = scenes.raykit(&["render", "huge.ray", "-o", "out.png"]);
    run.assert_exit(1);
    run.assert_says("[image-too-large] Error: a 1000000 x 1000000 image is more than the limit of 67108864 pixels");
    // At the `screen` line that asks for it.
    run.assert_says("huge.ray:3:1");
    assert!(!scenes.path("out.png").exists());
    let run = scenes.check("huge.ray");
    run.assert_exit(0);
    run.assert_says("[screen-too-large] Warning: `screen 1000000 1000000` is 1000000000000 pixels");
    run.assert_says("huge.ray:3:1");
}

#[test]
fn a_maxdepth_of_100000_renders_within_the_depth_cap() {
    let scenes = Scenes::new();
    scenes.write(
        "deep.ray",
        format!("{STAGE}maxdepth 100000\nsurface mirror reflect 1\nsphere mirror 1 0 0 0\nsphere mirror 1 0 0 2.5\n"),
    );
    scenes.render("deep.ray", &[]).assert_exit(0);
    assert!(scenes.path("out.png").is_file());
}

#[test]
fn a_blob_of_100000_elements_is_checked_and_rendered() {
    let elements: Vec<String> = (0..100_000)
        .map(|i| {
            format!(
                "1 0.1 {} 0 {}",
                f64::from(i % 100) / 50.0 - 1.0,
                f64::from(i / 100) / 500.0 - 1.0
            )
        })
        .collect();
    let scenes = Scenes::new();
    scenes.write(
        "blob.ray",
        format!("{STAGE}blob 0.5 {}\n", elements.join(" ")),
    );
    let run = scenes.check("blob.ray");
    run.assert_exit(0);
    run.assert_says("0 errors");
    scenes
        .raykit(&[
            "render",
            "blob.ray",
            "-o",
            "out.png",
            "--size",
            "2x2",
            "--preview",
        ])
        .assert_exit(0);
    assert!(scenes.path("out.png").is_file());
}

#[test]
fn invalid_utf8_is_a_warning_at_its_byte() {
    let scenes = Scenes::new();
    scenes.write(
        "latin1.ray",
        b"eyep 0 -8 0\nlight 1 point 0 -8 5\n\xff\xfe bogus\n",
    );
    let run = scenes.check("latin1.ray");
    run.assert_exit(1);
    run.assert_says("[invalid-utf8] Warning: bytes 0xFF 0xFE are not UTF-8");
    run.assert_says("latin1.ray:3:1");
    run.assert_says("latin1.ray:3:4");
}

#[test]
fn a_nul_byte_is_an_invalid_character() {
    let scenes = Scenes::new();
    scenes.write("nul.ray", format!("{STAGE}sphere 1 0 0 0\0\n"));
    let run = scenes.check("nul.ray");
    run.assert_exit(1);
    run.assert_says("the character `\\0` (U+0000) is not part of the scene language");
    run.assert_says("nul.ray:3:15");
    assert!(!run.text().contains('\0'), "a NUL reached the terminal");
}

#[test]
fn crlf_and_lone_cr_count_lines_as_editors_do() {
    let scenes = Scenes::new();
    scenes.write(
        "crlf.ray",
        "eyep 0 -8 0\r\nlight 1 point 0 -8 5\r\n  sphere 1 2 3\r\n",
    );
    scenes.write(
        "cr.ray",
        "eyep 0 -8 0\rlight 1 point 0 -8 5\r  sphere 1 2 3\r",
    );
    for name in ["crlf.ray", "cr.ray"] {
        let run = scenes.check(name);
        run.assert_exit(1);
        run.assert_says("`sphere` takes a radius and a centre: 4 numbers, found 3");
        run.assert_says(&format!("{name}:3:3"));
    }
}

#[test]
fn a_png_read_as_a_scene_gives_errors_not_garbage() {
    let png = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/render/primitives.png"),
    )
    .expect("a golden image of the renderer's tests");
    let scenes = Scenes::new();
    scenes.write("picture.ray", &png);
    let run = scenes.check("picture.ray");
    run.assert_exit(1);
    run.assert_says("[invalid-utf8] Warning");
    run.assert_says("picture.ray:1:1");
    let control = run
        .stdout
        .chars()
        .find(|c| c.is_control() && !matches!(c, '\n' | '\t'));
    assert_eq!(control, None, "a control character reached the terminal");
}

#[test]
fn an_unterminated_comment_is_an_error_at_its_start() {
    let scenes = Scenes::new();
    scenes.write(
        "open.ray",
        format!("{STAGE}sphere 1 0 0 0 /* never closed\nsphere 2 0 0 0\n"),
    );
    let run = scenes.check("open.ray");
    run.assert_exit(1);
    run.assert_says("[unterminated-comment] Error: this comment is never closed");
    run.assert_says("open.ray:3:16");
}

/// A scene of one heightfield read from `field.hf`.
fn heightfield_scene(field: &[u8]) -> Scenes {
    let scenes = Scenes::new();
    scenes.write("field.ray", format!("{STAGE}heightfield field.hf\n"));
    scenes.write("field.hf", field);
    scenes
}

#[test]
fn broken_heightfields_are_errors_at_their_use() {
    let truncated = [3i32.to_ne_bytes().as_slice(), &[0; 10]].concat();
    let huge = [8192i32.to_ne_bytes().as_slice(), &[0; 100]].concat();
    let cases: [(&[u8], &str); 3] = [
        (&truncated, "a size of 3 needs 9 altitudes; the file has 2"),
        (
            &huge,
            "a size of 8192 needs 67108864 altitudes; the file has 25",
        ),
        (
            b"this is not a heightfield\n",
            "is not one raykit reads (2 to 8192)",
        ),
    ];
    for (bytes, problem) in cases {
        let scenes = heightfield_scene(bytes);
        let run = scenes.render("field.ray", &[]);
        run.assert_exit(1);
        run.assert_says("[bad-heightfield] Error: the heightfield `field.hf` cannot be read");
        run.assert_says(problem);
        run.assert_says("field.ray:3:1");
        assert!(!scenes.path("out.png").exists());
    }
}

#[test]
fn broken_image_textures_are_errors_at_their_use() {
    let png = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/render/primitives.png"),
    )
    .expect("a golden image of the renderer's tests");
    let cases: [(&[u8], &str); 3] = [
        (
            b"4 4\n\0\0\0",
            "4 x 4 pixels need 48 bytes after the header; the file has 3",
        ),
        (
            b"100000 100000\n\0\0\0",
            "100000 x 100000 is not an image size raykit reads",
        ),
        (&png, "the header is not text"),
    ];
    for (bytes, problem) in cases {
        let scenes = Scenes::new();
        scenes.write(
            "texture.ray",
            format!("{STAGE}sphere 1 0 0 0 texture image picture.img\n"),
        );
        scenes.write("picture.img", bytes);
        let run = scenes.render("texture.ray", &[]);
        run.assert_exit(1);
        run.assert_says(
            "[bad-image] Error: the image `picture.img` is not in rayshade's plain format",
        );
        run.assert_says(problem);
        run.assert_says("texture.ray:3:16");
        assert!(!scenes.path("out.png").exists());
    }
}

#[test]
fn including_a_device_is_an_error_not_a_hang() {
    let scenes = Scenes::new();
    scenes.write(
        "zero.ray",
        format!("{STAGE}#include \"/dev/zero\"\nsphere 1 0 0 0\n"),
    );
    let run = scenes.check("zero.ray");
    run.assert_exit(1);
    run.assert_says("[include-unreadable] Error: cannot read /dev/zero: it is not a regular file");
    run.assert_says("zero.ray:3:11");
}

#[test]
fn formatting_100000_nested_lists_stays_in_proportion() {
    let depth = 100_000;
    let scene = format!(
        "{STAGE}{}sphere 1 0 0 0\n{}",
        "list\n".repeat(depth),
        "end\n".repeat(depth)
    );
    let scenes = Scenes::new();
    scenes.write("lists.ray", &scene);
    scenes.raykit(&["fmt", "lists.ray"]).assert_exit(0);
    let formatted = std::fs::read(scenes.path("lists.ray")).unwrap();
    assert!(
        formatted.len() < 100 * scene.len(),
        "{} bytes from {}",
        formatted.len(),
        scene.len()
    );
    scenes
        .raykit(&["fmt", "--check", "lists.ray"])
        .assert_exit(0);
}
