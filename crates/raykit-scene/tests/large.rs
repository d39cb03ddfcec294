//! A 10 MB scene of 100,000 triangles, the size the language server must
//! keep up with.

use std::time::Instant;

use raykit_scene::{build, BuildOptions};
use raykit_span::{SourceDb, SourceFile};

#[test]
fn a_hundred_thousand_triangles_build_in_well_under_100_ms() {
    let text = raykit_scenegen::triangles(100_000);
    assert!(text.len() > 10_000_000, "{} bytes", text.len());
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_text("triangles.ray", None, text));
    let pre = raykit_preprocessor::preprocess(
        &mut db,
        root,
        &Default::default(),
        &raykit_preprocessor::DiskLoader,
    );
    let parse = raykit_parser::parse(&pre, &db, root);
    assert!(parse.diagnostics.is_empty());

    let started = Instant::now();
    let built = build(&parse.file, &BuildOptions::default());
    let elapsed = started.elapsed();
    eprintln!("scene built in {elapsed:?}");
    assert!(
        built.diagnostics.is_empty(),
        "{:?}",
        &built.diagnostics[..1]
    );
    assert_eq!(built.scene.primitive_counts()["triangle"], 100_000);
    // The budget is for optimised builds (about 16 ms on the 2-core
    // machine); a debug build is several times slower.
    let budget_ms = if cfg!(debug_assertions) { 1_000 } else { 40 };
    assert!(elapsed.as_millis() < budget_ms, "{elapsed:?}");
}
