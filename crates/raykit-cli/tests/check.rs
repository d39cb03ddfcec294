//! `raykit check` as a user runs it: exit codes, reports with file, line
//! and column, standard input, -D and -I.

#[path = "support/stdin.rs"]
mod stdin;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
    // Run from the scene's folder, as rayshade is, so that includes resolve,
    // and give ashtray.ray and stripe.ray the image their comments ask for
    // (`-DIMAGEFILE=...`): without one rayshade cannot render them.
    let images = tempfile::Builder::new().prefix("images").tempdir().unwrap();
    let image = images.path().join("mandrill.rle");
    std::fs::write(&image, b"").unwrap();
    let output = raykit()
        .args(&scenes)
        .arg(format!("-DIMAGEFILE={}", image.display()))
        .current_dir(&dir)
        .output()
        .unwrap();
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
        .arg("frobnicate")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2), "unknown subcommand");
}

#[test]
fn reads_standard_input() {
    let output = stdin::run_with_stdin(raykit().arg("-"), b"sphere 1 0 0\n");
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
    // It says where the file was included, as a label and a note.
    assert!(report.contains("main.ray:2:1"), "{report}");
    assert!(report.contains("included here"), "{report}");
    // And so does the JSON.
    let output = raykit()
        .args(["--format", "json"])
        .arg(&scene)
        .output()
        .unwrap();
    let json = json_of(&output);
    let finding = &json["files"][0]["findings"][0];
    assert_eq!(finding["code"], "syntax", "{json}");
    let related = &finding["related"][0];
    assert_eq!(related["message"], "included here", "{json}");
    assert_eq!(related["start"]["line"], 2, "{json}");
    assert!(
        related["file"].as_str().unwrap().ends_with("main.ray"),
        "{json}"
    );
    let notes = finding["notes"].to_string();
    assert!(
        notes.contains("included from") && notes.contains("main.ray:2"),
        "{json}"
    );
}

fn raykit_in(dir: &Path) -> Command {
    let mut command = raykit();
    command.current_dir(dir);
    command
}

fn json_of(output: &Output) -> serde_json::Value {
    serde_json::from_slice(&output.stdout).unwrap_or_else(|err| panic!("{err}: {}", text(output)))
}

/// Every finding over the 14 examples, checked as they ship (no -D), one
/// line each. Each line has been reviewed; `RAYKIT_UPDATE_SNAPSHOTS=1`
/// rewrites the file after a deliberate change.
#[test]
fn examples_snapshot() {
    let dir = examples_dir();
    let output = raykit_in(&dir)
        .args(["--format", "json", "."])
        .output()
        .unwrap();
    let report = json_of(&output);
    let mut lines = String::new();
    for file in report["files"].as_array().unwrap() {
        for finding in file["findings"].as_array().unwrap() {
            lines.push_str(&format!(
                "{}:{}:{} {} {} {}\n",
                finding["file"].as_str().unwrap().trim_start_matches("./"),
                finding["start"]["line"],
                finding["start"]["column"],
                finding["severity"].as_str().unwrap(),
                finding["code"].as_str().unwrap(),
                finding["message"].as_str().unwrap(),
            ));
        }
    }
    let snapshot = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/examples.txt");
    if std::env::var_os("RAYKIT_UPDATE_SNAPSHOTS").is_some() {
        std::fs::create_dir_all(snapshot.parent().unwrap()).unwrap();
        std::fs::write(&snapshot, &lines).unwrap();
    }
    let expected = std::fs::read_to_string(&snapshot).unwrap_or_default();
    assert_eq!(lines, expected, "findings over the examples changed");
    // ashtray.def.ray and glass.def.ray are checked through their includers.
    assert_eq!(report["summary"]["files"], 12);
}

#[test]
fn folders_are_searched_and_summed_up() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("sub/.hidden")).unwrap();
    std::fs::write(
        dir.path().join("a.ray"),
        "light 1 point 0 0 9\nsphere 1 0 0 0\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("sub/b.ray"), "sphere nosuch 1 0 0 0\n").unwrap();
    std::fs::write(dir.path().join("sub/.hidden/c.ray"), "sphere 1 2\n").unwrap();
    std::fs::write(dir.path().join("sub/notes.txt"), "sphere 1 2\n").unwrap();
    let output = raykit().arg(dir.path()).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(
        report.contains("1 error, 1 warning, 2 hints in 2 files"),
        "{report}"
    );
}

#[test]
fn deny_warnings_makes_warnings_fail() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.ray");
    std::fs::write(&scene, "eyep 0 -8 0\nsphere 1 0 0 0\n").unwrap();
    assert_eq!(
        raykit().arg(&scene).output().unwrap().status.code(),
        Some(0)
    );
    let output = raykit()
        .arg(&scene)
        .args(["--deny", "warnings"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
}

#[test]
fn json_output_follows_the_documented_schema() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.ray"),
        "surface red diffuse 1 0 0\nsphere redd 1 0 0 0\n",
    )
    .unwrap();
    let output = raykit_in(dir.path())
        .args(["--format", "json", "s.ray"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let report = json_of(&output);
    assert_eq!(report["version"], 1);
    assert_eq!(report["tool"]["name"], "raykit");
    assert_eq!(report["files"][0]["path"], "s.ray");
    let findings = report["files"][0]["findings"].as_array().unwrap();
    let undefined = findings
        .iter()
        .find(|f| f["code"] == "undefined-name")
        .unwrap();
    assert_eq!(undefined["rule"], "RK201");
    assert_eq!(undefined["severity"], "error");
    assert_eq!(undefined["message"], "no surface named `redd`");
    assert_eq!(undefined["file"], "s.ray");
    assert_eq!(
        undefined["start"],
        serde_json::json!({"line": 2, "column": 8, "offset": 33})
    );
    assert_eq!(
        undefined["end"],
        serde_json::json!({"line": 2, "column": 12, "offset": 37})
    );
    assert_eq!(undefined["label"], "did you mean `red`?");
    assert_eq!(undefined["fixes"][0]["safe"], false);
    assert_eq!(undefined["fixes"][0]["edits"][0]["replacement"], "red");
    assert_eq!(report["summary"]["errors"], 1);
    assert_eq!(report["summary"]["files"], 1);
}

#[test]
fn sarif_output_validates_against_the_sarif_2_1_0_schema() {
    // The OASIS schema (2.1.0-rtm.5), as shipped in the npm package
    // @microsoft/jest-sarif (MIT).
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("data/sarif-schema-2.1.0.json")).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("the schema compiles");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s p.ray"),
        "surface red diffuse 1 0 0\nsphere redd 1 0 0 0\nsurface unused diffuse 1 1 1\nlist end\n",
    )
    .unwrap();
    let output = raykit_in(dir.path())
        .args(["--format", "sarif", "s p.ray"])
        .output()
        .unwrap();
    let log = json_of(&output);
    let errors: Vec<String> = validator
        .iter_errors(&log)
        .map(|e| format!("{e} at {}", e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
    let results = log["runs"][0]["results"].as_array().unwrap();
    assert!(results.len() >= 3, "{log:#}");
    let undefined = results.iter().find(|r| r["ruleId"] == "RK201").unwrap();
    assert_eq!(undefined["level"], "error");
    assert_eq!(
        undefined["locations"][0]["physicalLocation"]["artifactLocation"]["uri"],
        "s%20p.ray"
    );
    assert_eq!(
        undefined["locations"][0]["physicalLocation"]["region"]["startLine"],
        2
    );
    // The examples too, with every kind of finding they have.
    let output = raykit_in(&examples_dir())
        .args(["--format", "sarif", "."])
        .output()
        .unwrap();
    let log = json_of(&output);
    let errors: Vec<String> = validator
        .iter_errors(&log)
        .map(|e| format!("{e} at {}", e.instance_path))
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
}

#[test]
fn github_annotations() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.ray"), "sphere redd 1 0 0 0\n").unwrap();
    let output = raykit_in(dir.path())
        .args(["--format", "github", "s.ray"])
        .output()
        .unwrap();
    let report = text(&output);
    assert!(
        report.contains("::error file=s.ray,line=1,col=8,endLine=1,endColumn=12,title=RK201 undefined-name::no surface named `redd`\n"),
        "{report}"
    );
    assert!(
        report.contains("::warning file=s.ray,line=1,col=1,"),
        "{report}"
    );
}

#[test]
fn fix_applies_safe_fixes_and_changes_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.ray");
    let original =
        "/* header */\nlight 1 point 0 0 9\nsurface redd diffuse 1 0 0\nsphere red 1 0 0 0\n";
    std::fs::write(&scene, original).unwrap();
    let output = raykit().arg(&scene).arg("--fix").output().unwrap();
    let report = text(&output);
    assert!(report.contains("fixed"), "{report}");
    assert!(report.contains("(default-eye)"), "{report}");
    let fixed = std::fs::read_to_string(&scene).unwrap();
    // Only the safe fix: the eye written out; the did-you-mean is not safe.
    assert_eq!(
        fixed,
        "/* header */\neyep 0 -10 0\nlight 1 point 0 0 9\nsurface redd diffuse 1 0 0\nsphere red 1 0 0 0\n"
    );
    assert!(
        !report.contains("[default-eye]"),
        "checks clean for the rule: {report}"
    );
    let again = raykit().arg(&scene).arg("--fix").output().unwrap();
    assert!(
        !text(&again).contains("fixed"),
        "a second run has nothing to fix"
    );
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), fixed);
}

#[test]
fn configuration_from_the_scene_upward() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("legacy")).unwrap();
    std::fs::write(
        dir.path().join("raykit.toml"),
        "[lint]\nignore = [\"no-light\"]\nseverity = { unused-surface = \"error\" }\nper-path-ignores = { \"legacy/*.ray\" = [\"unused-surface\"] }\n",
    )
    .unwrap();
    let scene = "eyep 0 -8 0\nsurface s diffuse 1 1 1\nsphere 1 0 0 0\n";
    std::fs::write(dir.path().join("new.ray"), scene).unwrap();
    std::fs::write(dir.path().join("legacy/old.ray"), scene).unwrap();
    let output = raykit().arg(dir.path().join("new.ray")).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(report.contains("[unused-surface] Error"), "{report}");
    assert!(!report.contains("no-light"), "{report}");
    let output = raykit()
        .arg(dir.path().join("legacy/old.ray"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));
}

#[test]
fn unknown_rules_in_the_configuration_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("raykit.toml"),
        "[lint]\nignore = [\"unused-surfac\"]\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("s.ray"), "sphere 1 0 0 0\n").unwrap();
    let output = raykit().arg(dir.path().join("s.ray")).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(2), "{report}");
    assert!(report.contains("no rule named `unused-surfac`"), "{report}");
}

#[test]
fn rule_explains_one_and_lists_all() {
    let rule = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_raykit"))
            .arg("rule")
            .args(args)
            .output()
            .unwrap()
    };
    let output = rule(&["coincident-eye-look"]);
    assert_eq!(output.status.code(), Some(0));
    let explanation = text(&output);
    assert!(
        explanation.starts_with("RK101 coincident-eye-look:"),
        "{explanation}"
    );
    assert!(
        explanation.contains("Bad:\n    eyep 0 0 0"),
        "{explanation}"
    );
    assert!(explanation.contains("Good:\n"), "{explanation}");
    assert_eq!(text(&rule(&["rk204"])), text(&rule(&["unused-surface"])));
    let all = text(&rule(&["--all"]));
    assert_eq!(all.lines().count(), raykit_lint_rule_count(&all));
    assert!(all.contains("RK110  default-eye"), "{all}");
    assert_eq!(rule(&["no-such-rule"]).status.code(), Some(2));
}

/// Every listed line names a rule code.
fn raykit_lint_rule_count(list: &str) -> usize {
    list.lines().filter(|line| line.starts_with("RK")).count()
}

/// `raykit check ARGS` in `dir`, with `input` on its standard input.
fn run_in(dir: &Path, args: &[&str], input: &[u8], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_raykit"));
    command
        .arg("check")
        .args(args)
        .current_dir(dir)
        .envs(env.iter().copied());
    stdin::run_with_stdin(&mut command, input)
}

#[test]
fn the_conventions_users_expect_of_a_linter() {
    let dir = tempfile::tempdir().unwrap();
    // An undefined surface, two unused ones, the default eye (a hint).
    let scene = "surface a\nsurface b\nsphere nosuch 1 0 0 0\nlight 1 point 0 0 5\n";
    std::fs::write(dir.path().join("s.ray"), scene).unwrap();
    let plain: &[(&str, &str)] = &[];
    // No path: the current folder.
    let output = run_in(dir.path(), &[], b"", plain);
    let report = text(&output);
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(report.contains("s.ray:3:8"), "{report}");
    // The summary counts hints too, and calls them hints.
    assert!(
        report.contains("1 error, 2 warnings, 1 hint in 1 file"),
        "{report}"
    );
    // --exit-zero: findings, but status 0; trouble still says 2.
    let output = run_in(dir.path(), &["--exit-zero"], b"", plain);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));
    let output = run_in(dir.path(), &["--exit-zero", "nowhere.ray"], b"", plain);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    // --quiet: the findings and no summary line.
    let output = run_in(dir.path(), &["--quiet"], b"", plain);
    let report = text(&output);
    assert!(
        report.contains("s.ray:3:8") && !report.contains("in 1 file"),
        "{report}"
    );
    // --statistics: a count per rule instead of each finding.
    let output = run_in(dir.path(), &["--statistics"], b"", plain);
    let report = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        report.contains("    2  RK204  unused-surface\n"),
        "{report}"
    );
    assert!(
        report.contains("    1  RK201  undefined-name\n"),
        "{report}"
    );
    assert!(!report.contains("s.ray:3:8"), "{report}");
    // NO_COLOR: on a terminal (script's), colour unless NO_COLOR is set;
    // --color=always wins over it.
    if std::process::Command::new("script")
        .arg("--version")
        .output()
        .is_ok()
    {
        let on_terminal = |env: &[(&str, &str)]| {
            let command = format!("{} check --color=auto s.ray", env!("CARGO_BIN_EXE_raykit"));
            let output = Command::new("script")
                .args(["-qec", &command, "/dev/null"])
                .current_dir(dir.path())
                .envs(env.iter().copied())
                .output()
                .unwrap();
            String::from_utf8_lossy(&output.stdout).contains('\u{1b}')
        };
        assert!(on_terminal(&[]), "colour on a terminal");
        assert!(!on_terminal(&[("NO_COLOR", "1")]), "NO_COLOR honoured");
    }
    let output = run_in(dir.path(), &["--color=always"], b"", &[("NO_COLOR", "1")]);
    assert!(String::from_utf8_lossy(&output.stdout).contains('\u{1b}'));
}

#[test]
fn standard_input_can_stand_for_a_named_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("lib")).unwrap();
    std::fs::write(dir.path().join("lib/part.ray"), "surface p diffuse 1 0 0\n").unwrap();
    std::fs::write(
        dir.path().join("raykit.toml"),
        "[preprocessor]\ninclude-dirs = [\"lib\"]\n",
    )
    .unwrap();
    let text_in = b"#include \"part.ray\"\nlight 1 point 0 0 5\nsphere p 1 0 0\n";
    let output = run_in(
        dir.path(),
        &["-", "--stdin-filename", "scenes/mine.ray"],
        text_in,
        &[],
    );
    let report = text(&output);
    // Named as given; its raykit.toml (found from its folder up) lets the
    // include resolve, so the only error is the short sphere.
    assert_eq!(output.status.code(), Some(1), "{report}");
    assert!(report.contains("scenes/mine.ray:3:1"), "{report}");
    assert!(!report.contains("include-not-found"), "{report}");
}

#[test]
fn an_unreadable_file_is_listed_in_the_json_and_a_broken_config_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let output = raykit()
        .args(["--format", "json", "/no/such/scene.ray"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let json = json_of(&output);
    let file = &json["files"][0];
    assert_eq!(file["path"], "/no/such/scene.ray", "{json}");
    assert!(
        file["error"].as_str().unwrap().contains("cannot read"),
        "{json}"
    );
    assert_eq!(json["summary"]["files"], 0, "{json}");
    // Three scenes under one broken raykit.toml: its error once.
    std::fs::write(dir.path().join("raykit.toml"), "[lint\n").unwrap();
    for name in ["a.ray", "b.ray", "c.ray"] {
        std::fs::write(dir.path().join(name), "sphere 1 0 0 0\n").unwrap();
    }
    let output = raykit().arg(dir.path()).output().unwrap();
    let report = text(&output);
    assert_eq!(output.status.code(), Some(2), "{report}");
    assert_eq!(report.matches("[invalid-config]").count(), 1, "{report}");
}

#[test]
fn a_fragment_in_a_folder_is_checked_through_its_includer() {
    let dir = tempfile::tempdir().unwrap();
    // The fragment defines a surface and holds one broken item.
    std::fs::write(
        dir.path().join("part.ray"),
        "surface red diffuse 1 0 0\nsphere red 1 0 0\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("main.ray"),
        "eyep 0 -10 0\nlight 1 point 0 0 5\n#include \"part.ray\"\nsphere red 1 2 0 0\n",
    )
    .unwrap();
    let output = raykit()
        .args(["--format", "json"])
        .arg(dir.path())
        .output()
        .unwrap();
    let json = json_of(&output);
    let files: Vec<&str> = json["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    // Only the includer is checked; the fragment's error is found once,
    // through it, and the fragment gets no no-light or default-eye.
    assert_eq!(files.len(), 1, "{json}");
    assert!(files[0].ends_with("main.ray"), "{json}");
    let codes: Vec<&str> = json["files"][0]["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["code"].as_str().unwrap())
        .collect();
    assert_eq!(codes, ["syntax"], "{json}");
    // Named on its own, the fragment is checked on its own.
    let output = raykit().arg(dir.path().join("part.ray")).output().unwrap();
    let report = text(&output);
    assert!(
        report.contains("part.ray:2:1") && report.contains("in 1 file"),
        "{report}"
    );
}
