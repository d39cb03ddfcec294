//! The rayshade 4.0 example scenes, read from the shared folder beside the
//! repository (skipped, with a message, where it is absent).

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{run_file, Run};
use raykit_preprocessor::{DiskLoader, Options, TokenKind};

fn scenes_dir() -> Option<PathBuf> {
    let dir =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/rayshade4-examples");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!("skipped: no example scenes at {}", dir.display());
        None
    }
}

fn preprocess_scene(path: &Path, options: &Options) -> Run {
    let bytes = fs::read(path).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    run_file(
        &path.display().to_string(),
        Some(path.to_path_buf()),
        &text,
        options,
        &DiskLoader,
    )
}

#[test]
fn every_example_scene_preprocesses_without_errors() {
    let Some(dir) = scenes_dir() else { return };
    let mut seen = 0;
    for entry in fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if !name.ends_with(".ray") || name.ends_with(".def.ray") {
            continue;
        }
        let run = preprocess_scene(&path, &Options::default());
        let errors: Vec<_> = run
            .pre
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .collect();
        assert!(errors.is_empty(), "{name}: {errors:#?}");
        assert!(!run.pre.tokens.is_empty(), "{name}");
        seen += 1;
    }
    assert!(seen >= 10, "only {seen} scenes");
}

#[test]
fn ashtray_includes_its_definitions_and_expands_imagefile() {
    let Some(dir) = scenes_dir() else { return };
    let run = preprocess_scene(&dir.join("ashtray.ray"), &Options::default());
    run.assert_clean();
    assert_eq!(run.pre.includes.len(), 1);
    let def = run.pre.includes[0]
        .resolved
        .expect("ashtray.def.ray is found");
    assert!(run.db.get(def).name.ends_with("ashtray.def.ray"));
    assert!(run.pre.tokens.iter().any(|t| t.span.file == def));
    let image = run
        .pre
        .tokens
        .iter()
        .position(|t| t.kind == TokenKind::KwImage)
        .expect("an image texture");
    let file = run.pre.tokens[image + 1];
    assert_eq!(file.kind, TokenKind::Filename);
    assert_eq!(run.db.text(file.span), "/usr/u/utah/img/mandrill.rle");
    assert_eq!(run.db.text(run.pre.site(&file)), "IMAGEFILE");
}

#[test]
fn ashtray_with_imagefile_on_the_command_line() {
    let Some(dir) = scenes_dir() else { return };
    let options = Options {
        defines: vec![("IMAGEFILE".into(), Some("assets/testcard.img".into()))],
        ..Options::default()
    };
    let run = preprocess_scene(&dir.join("ashtray.ray"), &options);
    run.assert_clean();
    let image = run
        .pre
        .tokens
        .iter()
        .position(|t| t.kind == TokenKind::KwImage)
        .unwrap();
    let file = run.pre.tokens[image + 1];
    assert_eq!(file.kind, TokenKind::Filename);
    assert_eq!(run.db.text(file.span), "assets/testcard.img");
    // The scene's own #define was skipped by its #ifndef.
    assert_eq!(run.pre.macros.len(), 1);
}

#[test]
fn planet_expands_its_macros() {
    let Some(dir) = scenes_dir() else { return };
    let path = dir.join("planet.ray");
    let run = preprocess_scene(&path, &Options::default());
    run.assert_clean();
    let tokens = &run.pre.tokens;
    let scale = tokens
        .iter()
        .position(|t| t.kind == TokenKind::KwScale)
        .expect("EXPAND's scale");
    let expanded: Vec<&str> = tokens[scale..scale + 4]
        .iter()
        .map(|t| run.db.text(t.span))
        .collect();
    assert_eq!(expanded, vec!["scale", "0.7", "0.7", "0.7"]);
    assert_eq!(scale + 4, tokens.len(), "EXPAND(0.7) ends the scene");
    let source = fs::read_to_string(&path).unwrap();
    let use_at = source.find("EXPAND(0.7)").unwrap() as u32;
    for token in &tokens[scale..] {
        let site = run.pre.site(token);
        assert_eq!(run.db.text(site), "EXPAND(0.7)");
        assert_eq!(site.start, use_at);
    }
    // OCTAVES and LACUNARITY are object-like.
    let fbm = tokens
        .iter()
        .position(|t| t.kind == TokenKind::KwFbm)
        .unwrap();
    let arguments: Vec<&str> = tokens[fbm + 1..fbm + 8]
        .iter()
        .map(|t| run.db.text(t.span))
        .collect();
    assert_eq!(arguments, vec!["0.", "1.", "0.3", "2.", "6", "-", ".2"]);
    let octaves = tokens[fbm + 5];
    assert_eq!(run.db.text(run.pre.site(&octaves)), "OCTAVES");
}
