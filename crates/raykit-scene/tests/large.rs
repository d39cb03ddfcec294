//! A 12 MB scene of 100,000 triangles, the size the language server must
//! keep up with, builds completely. How fast is the benchmarks' business
//! (`cargo bench -p raykit-cli --bench check`), not a test's.

mod support;

use raykit_scene::{build, BuildOptions};

#[test]
fn a_hundred_thousand_triangles_build_completely() {
    let text = raykit_scenegen::triangles(100_000);
    assert!(text.len() > 10_000_000, "{} bytes", text.len());
    let parse = support::parse("triangles.ray", None, text.into_bytes()).1;
    assert!(parse.diagnostics.is_empty());

    let built = build(&parse.file, &BuildOptions::default());
    assert!(
        built.diagnostics.is_empty(),
        "{:?}",
        &built.diagnostics[..1]
    );
    assert_eq!(built.scene.primitive_counts()["triangle"], 100_000);
}
