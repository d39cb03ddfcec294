//! Every stage from text to scene, and the linter, on arbitrary bytes: no
//! panic, no hang, and every diagnostic is sound.
#![no_main]

use libfuzzer_sys::fuzz_target;
use raykit_analysis::{analyze, AnalysisOptions};
use raykit_lint::{lint, LintSettings};

fuzz_target!(|bytes: &[u8]| {
    let options = AnalysisOptions {
        preprocess: raykit_fuzz::preprocess_options(),
        ..AnalysisOptions::default()
    };
    let analysis = analyze(
        "input.ray",
        Some(raykit_fuzz::input_path()),
        bytes.to_vec(),
        &options,
        &raykit_fuzz::EchoLoader(bytes),
    );
    let findings = lint(&analysis, &LintSettings::default());
    raykit_fuzz::assert_diagnostics_sound(
        &analysis.db,
        analysis.diagnostics().into_iter().chain(&findings),
    );
});
