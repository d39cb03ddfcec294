//! A check that reads a scene piece by piece, holding neither its tokens
//! nor its syntax tree, finds what a full analysis finds and builds the
//! same scene: on every rayshade example and every scene of the project.
//! It keeps only the uses of names the linter reads.

use std::path::{Path, PathBuf};

use raykit_analysis::{analyze_path, AnalysisOptions};
use raykit_lint::{lint, LintSettings};
use raykit_parser::Reading;
use raykit_scene::{NameKind, Reference};

fn scenes_in(dir: &Path) -> Vec<PathBuf> {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|err| panic!("{}: {err}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "ray"))
        .collect();
    scenes.sort();
    scenes
}

#[test]
fn reading_piece_by_piece_finds_what_a_full_analysis_finds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let folders = [
        root.join("../shared/scenes/rayshade4-examples"),
        root.join("scenes"),
        root.join("tests/render"),
        root.join("tests/fmt"),
    ];
    let settings = LintSettings::default();
    let mut checked = 0;
    let mut resolved_uses_left_out = 0;
    for path in folders.iter().flat_map(|dir| scenes_in(dir)) {
        let analyze = |keep_syntax, reading| {
            let options = AnalysisOptions {
                keep_syntax,
                reading,
                ..AnalysisOptions::default()
            };
            analyze_path(&path, &options).unwrap()
        };
        let full = analyze(true, Reading::DEFAULT);
        // Cut into segments of a few lines, shared out between two threads
        // where they can be.
        let tiny_segments = Reading {
            split_files_from: 0,
            split_unit: 48,
            ..Reading::DEFAULT
        };
        let name = path.display();
        let two_threads = analyze(false, tiny_segments);
        assert_eq!(
            lint(&two_threads, &settings),
            lint(&full, &settings),
            "{name}: two threads"
        );
        assert!(
            two_threads.scene.scene == full.scene.scene,
            "{name}: the scene, two threads"
        );
        let streamed = analyze(false, Reading::DEFAULT);
        assert!(streamed.preprocessed.tokens.is_empty(), "{name}");
        assert!(streamed.parse.file.items.is_empty(), "{name}");
        assert_eq!(lint(&streamed, &settings), lint(&full, &settings), "{name}");
        assert!(
            streamed.scene.scene == full.scene.scene,
            "{name}: the scene"
        );
        let names = &full.scene.names;
        assert_eq!(
            streamed.scene.names.definitions, names.definitions,
            "{name}: the definitions, each with its count of uses"
        );
        let read_by_the_linter = |reference: &&Reference| {
            reference.definition.is_none() || reference.kind == NameKind::Variable
        };
        let kept: Vec<&Reference> = names.references.iter().filter(read_by_the_linter).collect();
        assert_eq!(
            streamed.scene.names.references.iter().collect::<Vec<_>>(),
            kept,
            "{name}: the uses kept"
        );
        if names.references.iter().any(|r| !read_by_the_linter(&r)) {
            resolved_uses_left_out += 1;
        }
        checked += 1;
    }
    assert!(checked >= 14 + 8, "{checked} scenes");
    assert!(resolved_uses_left_out >= 14, "{resolved_uses_left_out}");
}
