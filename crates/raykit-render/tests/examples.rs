//! The rayshade 4.0 examples: each renders without error, and each is
//! compared with rayshade 4.0's own picture of it.
//!
//! Debug builds are slow, so here the examples render small (48 x 48, one
//! sample) and the thresholds are set from scores measured at that size;
//! `cargo run --release -p raykit-render --example compare` scores them at
//! the references' own 256 x 256 and sampling, for the README.

use std::path::{Path, PathBuf};

use raykit_analysis::{analyze_path, AnalysisOptions};
use raykit_render::compare::mean_error;
use raykit_render::{render, RenderOptions, Resources};
use raykit_scene::Convention;

const EXAMPLES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/scenes/rayshade4-examples"
);
const RENDERS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/reference/renders"
);

/// The highest score (mean error at 16 x 16) each example may have: the
/// score measured when the test was written plus 0.02, so that a change
/// that breaks framing, lighting or materials fails.
const THRESHOLDS: &[(&str, f64)] = &[
    ("ashtray", 0.055),
    ("balls", 0.03),
    ("blob", 0.035),
    ("boxball", 0.045),
    ("coin", 0.025),
    ("csg", 0.03),
    ("glass", 0.045),
    ("mtv", 0.075),
    ("planet", 0.025),
    ("pool", 0.035),
    ("solids", 0.035),
    ("stripe", 0.045),
];

fn render_example(name: &str, size: u32, samples: Option<u32>) -> raykit_render::Rendered {
    let path = Path::new(EXAMPLES).join(format!("{name}.ray"));
    let mut options = AnalysisOptions::default();
    options.build.convention = Convention::Rayshade4;
    let testcard = Path::new(RENDERS).join("assets/testcard.img");
    options.preprocess.defines = vec![("IMAGEFILE".into(), Some(testcard.display().to_string()))];
    if name == "coin" {
        // The reference is the animation's last frame.
        options.build.frame = 31;
    }
    let analysis = analyze_path(&path, &options).expect("the example is readable");
    assert_eq!(
        analysis.error_count(),
        0,
        "{name}: {:?}",
        analysis.diagnostics()
    );
    let options = RenderOptions {
        size: Some([size, size]),
        samples,
        resources: Resources::new(vec![PathBuf::from(EXAMPLES)]),
        ..Default::default()
    };
    render(&analysis.scene.scene, &options, &|_, _| {})
        .unwrap_or_else(|err| panic!("{name} does not render: {err}"))
}

#[test]
fn every_example_renders_and_resembles_rayshades_picture() {
    let mut failures = Vec::new();
    for (name, threshold) in THRESHOLDS {
        let rendered = render_example(name, 48, Some(1));
        let ours = rendered.image.to_rgb8();
        let reference = image::open(Path::new(RENDERS).join(format!("{name}.png")))
            .expect("the reference is readable")
            .to_rgb8();
        let score = mean_error(&(&ours).into(), &(&reference).into(), 16);
        println!("{name:8} {score:.4}");
        if score > *threshold {
            failures.push(format!("{name}: {score:.4} > {threshold}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn the_examples_directory_has_no_scene_left_untested() {
    let mut names: Vec<String> = std::fs::read_dir(EXAMPLES)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".ray") && !n.ends_with(".def.ray"))
        .map(|n| n.trim_end_matches(".ray").to_owned())
        .collect();
    names.sort();
    let tested: Vec<&str> = THRESHOLDS.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, tested);
}
