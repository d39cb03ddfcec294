//! One settings layer: `raykit check` and the language server read the
//! same `raykit.toml` and the same overrides into the same findings, find
//! the same include and data files, and the server sees a changed
//! `raykit.toml` without a restart.

#[path = "support/lsp_client.rs"]
#[allow(
    dead_code,
    reason = "shared with the benchmark, which uses other parts"
)]
mod lsp_client;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use lsp_client::Server;
use serde_json::{json, Value};

const CONFIG: &str = "[lint]\nignore = [\"unused-surface\"]\n\n[lint.severity]\nno-light = \"error\"\ndefault-eye = \"warning\"\n";

/// (line from 1, code, severity) of each finding in the root file.
type Findings = BTreeSet<(u64, String, String)>;

fn check_json(args: &[&str]) -> Value {
    let output = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .arg("check")
        .args(["--format", "json"])
        .args(args)
        .output()
        .expect("raykit runs");
    serde_json::from_slice(&output.stdout).unwrap_or_else(|err| {
        panic!("{err}: {}", String::from_utf8_lossy(&output.stderr));
    })
}

fn checked(scene: &Path, args: &[&str]) -> Findings {
    let mut all = vec![scene.to_str().unwrap()];
    all.extend_from_slice(args);
    let report = check_json(&all);
    report["files"][0]["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["file"] == scene.to_str().unwrap())
        .map(|f| {
            (
                f["start"]["line"].as_u64().unwrap(),
                f["code"].as_str().unwrap().to_owned(),
                f["severity"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

fn severity_name(severity: &Value) -> String {
    match severity.as_u64() {
        Some(1) => "error",
        Some(2) => "warning",
        Some(3) => "info",
        _ => "hint",
    }
    .to_owned()
}

fn published(diagnostics: &[Value]) -> Findings {
    diagnostics
        .iter()
        .map(|d| {
            (
                d["range"]["start"]["line"].as_u64().unwrap() + 1,
                d["code"].as_str().unwrap().to_owned(),
                severity_name(&d["severity"]),
            )
        })
        .collect()
}

fn uri(path: &Path) -> String {
    format!("file://{}", path.display())
}

fn served(scene: &Path, settings: Value) -> Findings {
    let mut server = Server::start();
    server.initialize_with(json!({
        "processId": null,
        "rootUri": uri(scene.parent().unwrap()),
        "capabilities": {},
        "initializationOptions": settings,
    }));
    let text = std::fs::read_to_string(scene).unwrap();
    server.open(&uri(scene), &text);
    let diagnostics = server.diagnostics(&uri(scene), 1);
    server.stop();
    published(&diagnostics)
}

#[test]
fn check_and_the_server_find_the_same_under_one_raykit_toml() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("raykit.toml"), CONFIG).unwrap();
    let scenes = [
        (
            "lit.ray",
            "surface red diffuse 1 0 0\nsurface unused\nsphere red 1 0 0 0\n",
        ),
        (
            "broken.ray",
            "eyep 0 -10 0\nlight 1 point 0 0 5\nsphere 1 2 3\nsphere nosuch 1 0 0 0\n",
        ),
    ];
    for (name, text) in scenes {
        let scene = dir.path().join(name);
        std::fs::write(&scene, text).unwrap();
        let from_check = checked(&scene, &[]);
        assert!(!from_check.is_empty(), "{name}");
        assert_eq!(served(&scene, json!({})), from_check, "{name}");
    }
    // The file's choices hold: the rule it ignores is not reported, and
    // the two it changes have their new severities.
    let lit = checked(&dir.path().join("lit.ray"), &[]);
    assert!(
        lit.iter().all(|(_, code, _)| code != "unused-surface"),
        "{lit:?}"
    );
    assert!(
        lit.contains(&(3, "no-light".into(), "error".into())),
        "{lit:?}"
    );
    assert!(
        lit.iter()
            .any(|(_, code, severity)| code == "default-eye" && severity == "warning"),
        "{lit:?}"
    );
}

#[test]
fn include_folders_serve_includes_and_data_files_alike() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir_all(&lib).unwrap();
    std::fs::write(lib.join("defs.ray"), "surface ground diffuse .5 .5 .5\n").unwrap();
    // A 2 x 2 heightfield: its size, then four altitudes.
    let mut field = 2i32.to_ne_bytes().to_vec();
    for height in [0.0f32, 0.1, 0.2, 0.3] {
        field.extend(height.to_ne_bytes());
    }
    std::fs::write(lib.join("terrain.hf"), field).unwrap();
    let scene = dir.path().join("scene.ray");
    std::fs::write(
        &scene,
        "eyep 0 -10 5\nlight 1 point 0 0 5\n#include \"defs.ray\"\nheightfield ground terrain.hf\n",
    )
    .unwrap();
    let missing = |findings: &Findings| -> Vec<String> {
        findings
            .iter()
            .filter(|(_, code, _)| code.contains("not-found") || code == "undefined-surface")
            .map(|(_, code, _)| code.clone())
            .collect()
    };
    // Without the folder both say what they cannot find.
    let lone_check = checked(&scene, &[]);
    assert!(
        missing(&lone_check).contains(&"include-not-found".to_owned()),
        "{lone_check:?}"
    );
    assert_eq!(served(&scene, json!({})), lone_check);
    // With it, through -I and through the editor's includeDirs, neither does.
    let lib_arg = lib.to_str().unwrap();
    let with_check = checked(&scene, &["-I", lib_arg]);
    assert_eq!(missing(&with_check), Vec::<String>::new(), "{with_check:?}");
    let with_server = served(&scene, json!({"includeDirs": [lib_arg]}));
    assert_eq!(with_server, with_check);
    // The heightfield alone, without the include: -I finds it for both.
    std::fs::write(
        &scene,
        "eyep 0 -10 5\nlight 1 point 0 0 5\nheightfield terrain.hf\n",
    )
    .unwrap();
    let field_check = checked(&scene, &["-I", lib_arg]);
    assert_eq!(
        missing(&field_check),
        Vec::<String>::new(),
        "{field_check:?}"
    );
    assert_eq!(
        served(&scene, json!({"includeDirs": [lib_arg]})),
        field_check
    );
    assert!(
        checked(&scene, &[])
            .iter()
            .any(|(_, code, _)| code == "file-not-found"),
        "without the folder the heightfield is missing"
    );
}

#[test]
fn a_new_raykit_toml_takes_effect_when_the_client_says_it_changed() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.ray");
    let text = "eyep 0 -10 0\nsphere 1 0 0 0\n";
    std::fs::write(&scene, text).unwrap();
    let mut server = Server::start();
    server.initialize_with(json!({
        "processId": null,
        "rootUri": uri(dir.path()),
        "capabilities": {"workspace": {"didChangeWatchedFiles": {"dynamicRegistration": true}}},
    }));
    // The server asks to watch every raykit.toml.
    let registration = server.request_from_server("client/registerCapability");
    let watchers = &registration["params"]["registrations"][0];
    assert_eq!(watchers["method"], "workspace/didChangeWatchedFiles");
    assert_eq!(
        watchers["registerOptions"]["watchers"][0]["globPattern"],
        "**/raykit.toml"
    );
    server.send(json!({"jsonrpc": "2.0", "id": registration["id"], "result": null}));

    server.open(&uri(&scene), text);
    let before = published(&server.diagnostics(&uri(&scene), 1));
    assert!(
        before.contains(&(2, "no-light".into(), "warning".into())),
        "{before:?}"
    );
    let config = dir.path().join("raykit.toml");
    std::fs::write(&config, CONFIG).unwrap();
    server.notify(
        "workspace/didChangeWatchedFiles",
        json!({"changes": [{"uri": uri(&config), "type": 1}]}),
    );
    let after = published(&server.diagnostics(&uri(&scene), 1));
    assert!(
        after.contains(&(2, "no-light".into(), "error".into())),
        "{after:?}"
    );
    server.stop();
}
