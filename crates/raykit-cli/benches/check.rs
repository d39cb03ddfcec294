//! `raykit check` end to end on large generated scenes (up to 50 MB) and
//! on folders of 1,000 and 10,000 small ones: throughput and peak memory
//! of the real binary, one fresh process per run. What linting adds to the analysis is measured
//! in process by raykit-lint's own bench.
//!
//! Run with `cargo bench -p raykit-cli --bench check`; the figures go into
//! the README.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const RUNS: usize = 7;

struct Measurement {
    wall: Duration,
    peak_rss_kib: i64,
}

/// Runs the binary once and reads its peak resident set from `wait4`, which
/// reports that child alone.
#[expect(
    clippy::zombie_processes,
    reason = "the child is reaped by wait4, which also measures it"
)]
fn run_once(binary: &Path, target: &Path) -> Measurement {
    let start = Instant::now();
    let child = Command::new(binary)
        .arg("check")
        .arg(target)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("raykit runs");
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value for wait4 to overwrite.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: the pid is our own child, not yet waited for; both pointers are valid.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    let wall = start.elapsed();
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "check failed on {}",
        target.display()
    );
    Measurement {
        wall,
        peak_rss_kib: usage.ru_maxrss,
    }
}

/// How many small scenes the folder cases check.
const FOLDER_SCENES: [usize; 2] = [1_000, 10_000];

fn report_row(name: &str, bytes: usize, runs: &mut [Measurement]) {
    runs.sort_by_key(|m| m.wall);
    let median = &runs[RUNS / 2];
    let megabytes = bytes as f64 / 1e6;
    let peak_mb = runs.iter().map(|m| m.peak_rss_kib).max().unwrap_or(0) as f64 * 1024.0 / 1e6;
    println!(
        "| {name} | {megabytes:.1} MB | {:.0} ms | {:.0} MB/s | {peak_mb:.0} MB | {:.1}x |",
        median.wall.as_secs_f64() * 1e3,
        megabytes / median.wall.as_secs_f64(),
        peak_mb / megabytes,
    );
}

fn main() {
    let binary = Path::new(env!("CARGO_BIN_EXE_raykit"));
    let dir = tempfile::tempdir().expect("temp dir");
    let fifty_megabytes = raykit_scenegen::triangles_for_size(50_000_000);
    let scenes = [
        (
            "100k spheres in a grid".to_owned(),
            raykit_scenegen::spheres(100_000),
        ),
        (
            "100k triangles".to_owned(),
            raykit_scenegen::triangles(100_000),
        ),
        (
            format!("{}k triangles", fifty_megabytes / 1000),
            raykit_scenegen::triangles(fifty_megabytes),
        ),
    ];
    println!("| scene | size | median time | throughput | peak memory | memory / size |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for (name, text) in &scenes {
        let path = dir.path().join("scene.ray");
        std::fs::write(&path, text).expect("write scene");
        let mut runs: Vec<Measurement> = (0..RUNS).map(|_| run_once(binary, &path)).collect();
        report_row(name, text.len(), &mut runs);
    }
    for count in FOLDER_SCENES {
        let folder = dir.path().join(format!("folder{count}"));
        std::fs::create_dir(&folder).expect("scene folder");
        let mut bytes = 0;
        for index in 0..count {
            let text = raykit_scenegen::folder_scene(index);
            bytes += text.len();
            let name = raykit_scenegen::folder_scene_name(index);
            std::fs::write(folder.join(name), text).expect("write scene");
        }
        let mut runs: Vec<Measurement> = (0..RUNS).map(|_| run_once(binary, &folder)).collect();
        report_row(&format!("a folder of {count} scenes"), bytes, &mut runs);
    }
}
