//! The renderer on arbitrary scenes at a tiny size: a scene without errors
//! renders, or fails with error diagnostics, and never panics or hangs.
//! The first byte picks the options (preview or full, stereo or not).
#![no_main]

use libfuzzer_sys::fuzz_target;
use raykit_analysis::{analyze, AnalysisOptions};
use raykit_render::{render, Eye, RenderError, RenderOptions, Stereo};

/// Pixels across and up: enough to reach every code path of a pixel.
const SIZE: u32 = 4;

fuzz_target!(|bytes: &[u8]| {
    let Some((&choice, scene_bytes)) = bytes.split_first() else {
        return;
    };
    let options = AnalysisOptions {
        preprocess: raykit_fuzz::preprocess_options(),
        ..AnalysisOptions::default()
    };
    let analysis = analyze(
        "input.ray",
        None,
        scene_bytes.to_vec(),
        &options,
        &raykit_fuzz::EchoLoader(scene_bytes),
    );
    if analysis.error_count() > 0 {
        return;
    }
    let render_options = RenderOptions {
        size: Some([SIZE, SIZE]),
        preview: choice & 1 == 0,
        samples: Some(u32::from(choice >> 1 & 3) + 1),
        stereo: match choice >> 3 & 3 {
            1 => Some(Stereo::Eye(Eye::Left)),
            2 => Some(Stereo::Anaglyph),
            _ => None,
        },
        eye_separation: Some(0.5),
        max_pixels: u64::from(SIZE * SIZE),
        ..RenderOptions::default()
    };
    match render(&analysis.scene.scene, &render_options, &|_, _| {}) {
        Ok(rendered) => {
            assert_eq!(
                rendered.image.pixels.len(),
                (rendered.image.width * rendered.image.height) as usize
            );
        }
        Err(RenderError::Invalid(diagnostics)) => {
            assert!(
                diagnostics.iter().any(|d| d.is_error()),
                "a refusal without an error: {diagnostics:?}"
            );
            raykit_fuzz::assert_diagnostics_sound(&analysis.db, &diagnostics);
        }
        Err(RenderError::Cancelled) => panic!("a render nobody cancelled was cancelled"),
    }
});
