//! What linting adds to the analysis (preprocess, parse, build) of the
//! same scene, in process: the issue allows at most 30%.
//!
//! Run with `cargo bench -p raykit-lint --bench overhead`.

use std::time::{Duration, Instant};

use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};
use raykit_lint::{lint, LintSettings};

const RUNS: usize = 7;

/// The median of `RUNS` timings of `work`.
fn median_time(mut work: impl FnMut()) -> Duration {
    let mut times: Vec<Duration> = (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed()
        })
        .collect();
    times.sort();
    times[RUNS / 2]
}

fn main() {
    let options = AnalysisOptions {
        keep_syntax: false,
        ..Default::default()
    };
    let settings = LintSettings::default();
    println!("| scene | size | analysis | lint | lint / analysis |");
    println!("| --- | --- | --- | --- | --- |");
    for (name, text) in [
        ("100k spheres in a grid", raykit_scenegen::spheres(100_000)),
        ("100k triangles", raykit_scenegen::triangles(100_000)),
    ] {
        let analyse = || {
            analyze(
                "scene.ray",
                None,
                text.as_bytes().to_vec(),
                &options,
                &DiskLoader,
            )
        };
        let analysis_time = median_time(|| drop(std::hint::black_box(analyse())));
        let analysis = analyse();
        let lint_time = median_time(|| drop(std::hint::black_box(lint(&analysis, &settings))));
        println!(
            "| {name} | {:.1} MB | {:.0} ms | {:.1} ms | {:.1}% |",
            text.len() as f64 / 1e6,
            analysis_time.as_secs_f64() * 1e3,
            lint_time.as_secs_f64() * 1e3,
            100.0 * lint_time.as_secs_f64() / analysis_time.as_secs_f64(),
        );
    }
}
