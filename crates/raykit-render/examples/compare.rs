//! Scores every rayshade 4.0 example against rayshade's own render at
//! 256 x 256 with the scene's own sampling, and prints a Markdown table
//! for the README. With a folder argument, also writes raykit's pictures
//! there as NAME.png; a second argument picks one scene.
//!
//! cargo run --release -p raykit-render --example compare [-- OUT_DIR]

use std::path::{Path, PathBuf};
use std::time::Instant;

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

fn main() {
    let out_dir = std::env::args().nth(1).map(PathBuf::from);
    let mut names: Vec<String> = std::fs::read_dir(EXAMPLES)
        .expect("the examples folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".ray") && !n.ends_with(".def.ray"))
        .map(|n| n.trim_end_matches(".ray").to_owned())
        .collect();
    names.sort();
    if let Some(only) = std::env::args().nth(2) {
        names.retain(|n| *n == only);
    }
    println!("| scene | mean error (16 x 16) | ms |");
    println!("| --- | --- | --- |");
    for name in names {
        let mut options = AnalysisOptions::default();
        options.build.convention = Convention::Rayshade4;
        let testcard = Path::new(RENDERS).join("assets/testcard.img");
        options.preprocess.defines =
            vec![("IMAGEFILE".into(), Some(testcard.display().to_string()))];
        if name == "coin" {
            options.build.frame = 31;
        }
        let analysis = analyze_path(&Path::new(EXAMPLES).join(format!("{name}.ray")), &options)
            .expect("readable");
        let render_options = RenderOptions {
            size: Some([256, 256]),
            resources: Resources::new(vec![PathBuf::from(EXAMPLES)]),
            ..Default::default()
        };
        let start = Instant::now();
        let rendered = match render(&analysis.scene.scene, &render_options, &|_, _| {}) {
            Ok(rendered) => rendered,
            Err(err) => {
                println!("| {name} | error: {err} | |");
                continue;
            }
        };
        let ms = start.elapsed().as_secs_f64() * 1000.0;
        let ours = rendered.image.to_rgb8();
        let reference = image::open(Path::new(RENDERS).join(format!("{name}.png")))
            .expect("reference")
            .to_rgb8();
        let score = mean_error(&(&ours).into(), &(&reference).into(), 16);
        println!("| {name} | {score:.3} | {ms:.0} |");
        if let Some(dir) = &out_dir {
            let _ = std::fs::create_dir_all(dir);
            ours.save(dir.join(format!("{name}.png")))
                .expect("writable");
        }
    }
}
