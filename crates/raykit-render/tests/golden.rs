//! Golden images: raykit's own scenes in `tests/render/` (one per feature
//! group) rendered at 64 x 64 and compared with the committed PNGs beside
//! them by mean error at 16 x 16, so that sampling noise or a last-bit
//! difference passes and a change that breaks shading fails.
//!
//! After an intended change, regenerate the PNGs (they are also the
//! README's gallery) with
//!
//!     RAYKIT_BLESS=1 cargo test -p raykit-render --test golden

use std::path::{Path, PathBuf};

use raykit_analysis::{analyze_path, AnalysisOptions};
use raykit_render::compare::mean_error;
use raykit_render::{render, RenderOptions, Resources};

const SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/render");
/// The largest mean error (0..1) a render may have against its golden image.
const TOLERANCE: f64 = 0.01;

fn scenes() -> Vec<PathBuf> {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(SCENES)
        .expect("tests/render")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ray"))
        .collect();
    scenes.sort();
    scenes
}

fn render_scene(path: &Path) -> image::RgbImage {
    let analysis = analyze_path(path, &AnalysisOptions::default()).expect("readable");
    assert_eq!(
        analysis.error_count(),
        0,
        "{}: {:?}",
        path.display(),
        analysis.diagnostics()
    );
    let options = RenderOptions {
        size: Some([64, 64]),
        resources: Resources::new(vec![PathBuf::from(SCENES)]),
        ..Default::default()
    };
    let rendered = render(&analysis.scene.scene, &options, &|_, _| {}).expect("renders");
    rendered.image.to_rgb8()
}

#[test]
fn own_scenes_match_their_golden_images() {
    let bless = std::env::var_os("RAYKIT_BLESS").is_some();
    let mut failures = Vec::new();
    let scenes = scenes();
    assert!(scenes.len() >= 7, "{scenes:?}");
    for scene in scenes {
        let ours = render_scene(&scene);
        let golden_path = scene.with_extension("png");
        if bless {
            ours.save(&golden_path).expect("writable");
            continue;
        }
        let golden = image::open(&golden_path)
            .unwrap_or_else(|err| panic!("{}: {err} (bless to create it)", golden_path.display()))
            .to_rgb8();
        let score = mean_error(&(&ours).into(), &(&golden).into(), 16);
        println!("{} {score:.4}", scene.display());
        if score > TOLERANCE {
            failures.push(format!("{}: {score:.4}", scene.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "differ from their golden images: {failures:?}"
    );
}
