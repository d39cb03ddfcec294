//! Formatting throughput on the 12 MB generated scene
//! (`raykit_scenegen::triangles(100_000)`): the syntax check that finds
//! the regions to keep and the formatting itself, as `raykit fmt` runs
//! them ([`format_file`]). Prints the median of 7 runs.

use std::time::{Duration, Instant};

use raykit_fmt::{format_file, FormatOptions, NoFiles, PreprocessOptions};

// The allocator the `raykit` binary uses, so the figure is what users see.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let scene = raykit_scenegen::triangles(100_000);
    let options = FormatOptions::default();
    let mut runs: Vec<Duration> = (0..7)
        .map(|_| {
            let start = Instant::now();
            let formatted = format_file(
                &scene,
                None,
                &PreprocessOptions::default(),
                &NoFiles,
                &options,
            );
            let elapsed = start.elapsed();
            assert!(formatted.len() > scene.len());
            elapsed
        })
        .collect();
    runs.sort();
    let median = runs[runs.len() / 2];
    let megabytes = scene.len() as f64 / 1e6;
    println!(
        "fmt: {megabytes:.1} MB in {:.0} ms (median of 7): {:.0} MB/s",
        median.as_secs_f64() * 1e3,
        megabytes / median.as_secs_f64()
    );
}
