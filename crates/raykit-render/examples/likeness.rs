//! Renders every shared scene as a user gets it and prints the likeness
//! to rayshade 4.0's picture as a Markdown table. `--out DIR` writes
//! raykit's pictures there too; `--sheet FILE` writes a contact sheet, a
//! row a scene, rayshade's picture on the left and raykit's on the right.
//! Arguments after the options keep only the scenes whose names contain
//! one of them.
//!
//! cargo run --release -p raykit-render --example likeness -- [--out DIR] [--sheet FILE] [NAME..]

#[path = "../tests/shared/mod.rs"]
mod shared;

use std::path::PathBuf;
use std::time::Instant;

use raykit_render::compare::Likeness;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut option = |name: &str| {
        let at = args.iter().position(|a| a == name)?;
        let value = args.drain(at..(at + 2).min(args.len())).nth(1);
        Some(PathBuf::from(
            value.unwrap_or_else(|| panic!("{name} needs a path")),
        ))
    };
    let (out, sheet) = (option("--out"), option("--sheet"));
    let mut pairs = Vec::new();
    println!("| scene | mean error | correlation | speckle ratio | ms | |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for scene in shared::shared_scenes() {
        if !args.is_empty() && !args.iter().any(|a| scene.name.contains(a.as_str())) {
            continue;
        }
        let reference = scene.reference_image();
        let start = Instant::now();
        let ours = scene.render([reference.width(), reference.height()]);
        let ms = start.elapsed().as_secs_f64() * 1000.0;
        let likeness = Likeness::of(&(&ours).into(), &(&reference).into());
        let verdict = likeness.failures().join("; ");
        println!(
            "| {} | {:.4} | {:.4} | {:.2} | {ms:.0} | {} |",
            scene.name,
            likeness.mean_error,
            likeness.correlation,
            likeness.speckle_ratio,
            if verdict.is_empty() { "ok" } else { &verdict }
        );
        if let Some(dir) = &out {
            let path = dir.join(scene.name.replace('/', "_")).with_extension("png");
            std::fs::create_dir_all(dir).expect("the output folder");
            ours.save(&path).expect("writable");
        }
        pairs.push((reference, ours));
    }
    if let Some(path) = sheet {
        contact_sheet(&pairs).save(&path).expect("writable");
    }
}

/// The pairs one above the other, each picture in a cell of the largest
/// one's size with a gap between.
fn contact_sheet(pairs: &[(image::RgbImage, image::RgbImage)]) -> image::RgbImage {
    const GAP: u32 = 8;
    let cell_w = pairs
        .iter()
        .map(|(r, o)| r.width().max(o.width()))
        .max()
        .unwrap_or(1);
    let cell_h = pairs
        .iter()
        .map(|(r, o)| r.height().max(o.height()))
        .max()
        .unwrap_or(1);
    let rows = pairs.len() as u32;
    let mut sheet = image::RgbImage::from_pixel(
        2 * cell_w + 3 * GAP,
        rows * (cell_h + GAP) + GAP,
        image::Rgb([255, 255, 255]),
    );
    for (row, (reference, ours)) in pairs.iter().enumerate() {
        let y = GAP + row as u32 * (cell_h + GAP);
        image::imageops::replace(&mut sheet, reference, i64::from(GAP), i64::from(y));
        image::imageops::replace(&mut sheet, ours, i64::from(2 * GAP + cell_w), i64::from(y));
    }
    sheet
}
