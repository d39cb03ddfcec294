//! The four guarantees on every real scene: rayshade's examples, the
//! repository's own scenes and the formatter's golden inputs.

mod common;

use std::path::{Path, PathBuf};

const EXAMPLES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/scenes/rayshade4-examples"
);
const REPOSITORY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn scenes_in(dir: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            scenes_in(&path, found);
        } else if path.extension().is_some_and(|ext| ext == "ray") {
            found.push(path);
        }
    }
}

fn check_all(dirs: &[PathBuf], at_least: usize) {
    let mut scenes = Vec::new();
    for dir in dirs {
        scenes_in(dir, &mut scenes);
    }
    scenes.sort();
    assert!(scenes.len() >= at_least, "found only {scenes:?}");
    for scene in scenes {
        let text = std::fs::read_to_string(&scene).unwrap();
        common::assert_guarantees(&scene.display().to_string(), &text, Some(&scene));
    }
}

#[test]
fn rayshade_examples_keep_the_four_guarantees() {
    check_all(&[PathBuf::from(EXAMPLES)], 14);
}

#[test]
fn repository_scenes_keep_the_four_guarantees() {
    let root = Path::new(REPOSITORY);
    check_all(&[root.join("scenes"), root.join("tests")], 1);
}
