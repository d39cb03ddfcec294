//! The crate boundaries ARCHITECTURE.md promises ("Architecture
//! Invariant"), read from the manifests and the sources: a change that
//! crosses one fails here rather than in review.

use std::path::{Path, PathBuf};

const CRATES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn crate_dir(name: &str) -> PathBuf {
    Path::new(CRATES).join(name)
}

fn workspace_crates() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(CRATES)
        .unwrap()
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|name| crate_dir(name).join("Cargo.toml").is_file())
        .collect();
    names.sort();
    names
}

/// The normal dependencies (not dev or build) of a crate.
fn dependencies(name: &str) -> Vec<String> {
    let manifest = std::fs::read_to_string(crate_dir(name).join("Cargo.toml")).unwrap();
    let manifest: toml::Table = manifest.parse().unwrap();
    manifest
        .get("dependencies")
        .and_then(toml::Value::as_table)
        .map(|table| table.keys().cloned().collect())
        .unwrap_or_default()
}

/// Every `.rs` file under a crate's `src`, with its text.
fn sources(name: &str) -> Vec<(PathBuf, String)> {
    let mut found = Vec::new();
    let mut folders = vec![crate_dir(name).join("src")];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                found.push((path, text));
            }
        }
    }
    found
}

/// The lines of `name`'s sources outside `#[cfg(test)]` modules that
/// contain one of `words`.
fn uses(name: &str, words: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for (path, text) in sources(name) {
        if path.file_name().is_some_and(|f| f == "tests.rs") {
            continue;
        }
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        for (number, line) in code.lines().enumerate() {
            if words.iter().any(|word| line.contains(word)) {
                found.push(format!(
                    "{}:{}: {}",
                    path.display(),
                    number + 1,
                    line.trim()
                ));
            }
        }
    }
    found
}

#[test]
fn the_renderer_reads_only_the_scene_model() {
    let allowed = [
        "raykit-span",
        "raykit-diagnostics",
        "raykit-scene",
        "glam",
        "image",
        "rayon",
    ];
    let extra: Vec<String> = dependencies("raykit-render")
        .into_iter()
        .filter(|d| !allowed.contains(&d.as_str()))
        .collect();
    assert!(extra.is_empty(), "raykit-render depends on {extra:?}");
}

#[test]
fn the_linter_reads_the_scene_not_the_syntax_tree() {
    let parser: Vec<String> = dependencies("raykit-lint")
        .into_iter()
        .filter(|d| d == "raykit-parser")
        .collect();
    assert!(
        parser.is_empty(),
        "raykit-lint depends on the parser (tests may, as a dev-dependency)"
    );
}

#[test]
fn only_the_language_server_knows_the_protocol() {
    for name in workspace_crates() {
        if name == "raykit-lsp" {
            continue;
        }
        let protocol: Vec<String> = dependencies(&name)
            .into_iter()
            .filter(|d| d.contains("lsp"))
            .filter(|d| !(name == "raykit-cli" && d == "raykit-lsp"))
            .collect();
        assert!(protocol.is_empty(), "{name} depends on {protocol:?}");
    }
}

#[test]
fn the_lexer_and_the_parser_know_nothing_of_threads_or_files() {
    for name in ["raykit-lexer", "raykit-parser"] {
        let found = uses(name, &["std::thread", "rayon", "std::fs", "memmap"]);
        assert!(found.is_empty(), "{found:#?}");
    }
}

#[test]
fn only_the_settings_layer_reads_raykit_toml() {
    for name in workspace_crates() {
        if name == "raykit-config" || name == "raykit-settings" {
            continue;
        }
        let found = uses(
            &name,
            &["raykit_config::load", "raykit_config::find", "load_for("],
        );
        assert!(found.is_empty(), "{found:#?}");
    }
}

fn readme() -> String {
    std::fs::read_to_string(Path::new(CRATES).join("../README.md")).unwrap()
}

#[test]
fn the_readme_is_the_users_page_in_at_most_350_lines() {
    let lines = readme().lines().count();
    assert!(
        lines <= 350,
        "README.md has {lines} lines; figures and history go to BENCHMARKS.md"
    );
}

#[test]
fn the_readme_documents_every_raykit_toml_key() {
    let readme = readme();
    // Every key the schema accepts (raykit-config denies unknown ones).
    let keys = [
        "[preprocessor] include-dirs",
        "[preprocessor] defines",
        "[lint] select",
        "[lint] ignore",
        "[lint.severity]",
        "[lint.per-path-ignores]",
        "[format] use-tabs",
        "[format] indent-width",
        "[limits] include-depth",
        "[limits] expansion-tokens",
        "[limits] file-size",
        "[limits] nesting-depth",
        "[limits] max-pixels",
        "[limits] render-time",
    ];
    for key in keys {
        assert!(
            readme.contains(&format!("`{key}`")),
            "README.md does not document {key}"
        );
    }
    let schema = std::fs::read_to_string(crate_dir("raykit-config").join("src/lib.rs")).unwrap();
    for key in keys {
        let name = key
            .rsplit([' ', '.', '[', ']'])
            .find(|p| !p.is_empty())
            .unwrap();
        let field = name.replace('-', "_");
        assert!(
            schema.contains(&format!("pub {field}:")),
            "{key} is not in raykit-config's schema"
        );
    }
}

#[test]
fn the_server_is_split_by_feature_and_converts_positions_in_one_place() {
    for (path, text) in sources("raykit-lsp") {
        let lines = text.lines().count();
        assert!(
            lines <= 700,
            "{} has {lines} lines (at most 700)",
            path.display()
        );
        if path.file_name().is_some_and(|f| f != "convert.rs") {
            for word in ["LineIndex", "LineCol"] {
                assert!(
                    !text.contains(word),
                    "{} converts positions ({word}): convert.rs does",
                    path.display()
                );
            }
        }
    }
}
