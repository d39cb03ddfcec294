//! The real scenes in `../shared/scenes` that rayshade 4.0 drew for
//! `../shared/reference/renders`, and raykit's render of each as a user
//! gets it: default settings, the reference's size. Shared by the likeness
//! test and the `likeness` example (README's table and contact sheet).

use std::path::{Path, PathBuf};

use raykit_analysis::{analyze_path, AnalysisOptions};
use raykit_render::{render, RenderOptions, Resources};

pub const SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/scenes");
pub const RENDERS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/reference/renders"
);

/// One scene and rayshade's picture of it.
pub struct SharedScene {
    /// Its path under `../shared/scenes`, e.g. `raynotes/7-TEXTUR/STRIPE.RAY`.
    pub name: String,
    pub path: PathBuf,
    pub reference: PathBuf,
}

/// Every scene with a reference render, in name order: the examples
/// (`NAME.ray`, drawn as `renders/NAME.png`), `raynotes/**` and `spd/`
/// (drawn beside the examples under the same relative path).
pub fn shared_scenes() -> Vec<SharedScene> {
    let root = Path::new(SCENES);
    let mut scenes = Vec::new();
    let mut folders = vec![
        root.join("rayshade4-examples"),
        root.join("raynotes"),
        root.join("spd"),
    ];
    while let Some(folder) = folders.pop() {
        let entries =
            std::fs::read_dir(&folder).unwrap_or_else(|err| panic!("{}: {err}", folder.display()));
        for entry in entries {
            let path = entry.expect("a folder entry").path();
            if path.is_dir() {
                folders.push(path);
                continue;
            }
            let file = path.file_name().unwrap().to_string_lossy().to_string();
            let is_scene =
                file.to_ascii_lowercase().ends_with(".ray") && !file.ends_with(".def.ray");
            if !is_scene {
                continue;
            }
            let relative = path.strip_prefix(root).unwrap().to_owned();
            let drawn = match relative.strip_prefix("rayshade4-examples") {
                Ok(example) => example.to_owned(),
                Err(_) => relative.clone(),
            };
            scenes.push(SharedScene {
                name: relative.to_string_lossy().replace('\\', "/"),
                reference: Path::new(RENDERS).join(drawn.with_extension("png")),
                path,
            });
        }
    }
    scenes.sort_by(|a, b| a.name.cmp(&b.name));
    scenes
}

impl SharedScene {
    /// The options the reference was drawn with: the test card for the
    /// scenes that texture `IMAGEFILE`, the last frame of `coin`.
    pub fn analysis_options(&self) -> AnalysisOptions {
        let mut options = AnalysisOptions::default();
        let testcard = Path::new(RENDERS).join("assets/testcard.img");
        options.preprocess.defines =
            vec![("IMAGEFILE".into(), Some(testcard.display().to_string()))];
        if self.name.ends_with("/coin.ray") {
            options.build.frame = 31;
        }
        options
    }

    pub fn reference_image(&self) -> image::RgbImage {
        image::open(&self.reference)
            .unwrap_or_else(|err| panic!("{}: {err}", self.reference.display()))
            .to_rgb8()
    }

    /// raykit's picture of the scene at the reference's size.
    pub fn render(&self, size: [u32; 2]) -> image::RgbImage {
        let analysis = analyze_path(&self.path, &self.analysis_options()).expect("readable");
        let errors: Vec<_> = analysis
            .diagnostics()
            .into_iter()
            .filter(|d| d.is_error())
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", self.name);
        let options = RenderOptions {
            size: Some(size),
            resources: Resources::new(vec![self.path.parent().unwrap().to_owned()]),
            ..Default::default()
        };
        render(&analysis.scene.scene, &options, &|_, _| {})
            .unwrap_or_else(|err| panic!("{} does not render: {err}", self.name))
            .image
            .to_rgb8()
    }
}
