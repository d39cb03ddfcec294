//! No input makes the linter panic: every example scene cut short at many
//! points, and with its bytes shuffled, is linted to the end.

use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};
use raykit_lint::{lint, LintSettings};

const EXAMPLES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/scenes/rayshade4-examples"
);

fn lint_bytes(bytes: Vec<u8>) {
    let analysis = analyze(
        "t.ray",
        None,
        bytes,
        &AnalysisOptions::default(),
        &DiskLoader,
    );
    let _ = lint(&analysis, &LintSettings::default());
}

#[test]
fn cut_and_scrambled_examples() {
    let mut scenes = 0;
    for entry in std::fs::read_dir(EXAMPLES).expect("the examples beside the checkout") {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|ext| ext != "ray") {
            continue;
        }
        scenes += 1;
        let bytes = std::fs::read(&path).unwrap();
        let step = (bytes.len() / 60).max(1);
        for cut in (0..bytes.len()).step_by(step) {
            lint_bytes(bytes[..cut].to_vec());
            // Swapping a byte for a digit, a minus or a zero turns radii,
            // normals and counts into the degenerate cases.
            for replacement in [b'0', b'-', b'.'] {
                let mut scrambled = bytes.clone();
                scrambled[cut] = replacement;
                lint_bytes(scrambled);
            }
        }
    }
    assert_eq!(scenes, 14);
}
