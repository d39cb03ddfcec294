//! `raykit check` end to end on large generated scenes (up to 50 MB) and
//! on folders of 1,000 and 10,000 small ones: throughput and peak memory
//! of the real binary, one fresh process per run. What linting adds to the analysis is measured
//! in process by raykit-lint's own bench.
//!
//! Run with `cargo bench -p raykit-cli --bench check`; the figures go into
//! the README. With `RAYKIT_COMPARE_WITH=/path/to/an/older/raykit`, the two
//! binaries run alternately, run by run, and each gets its rows: on a
//! machine whose speed drifts (this project's VM changes its page-fault
//! cost several times over within minutes), only a side by side comparison
//! says what a change did.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const RUNS: usize = 11;

/// The older binary to compare with, if any.
const COMPARE_WITH: &str = "RAYKIT_COMPARE_WITH";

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

/// Set in the environment of the bench's own child that writes the scenes.
const GENERATE_INTO: &str = "RAYKIT_BENCH_GENERATE_INTO";

/// The scenes measured: a name, and what makes the file or folder.
fn cases() -> Vec<(String, Case)> {
    let fifty_megabytes = raykit_scenegen::triangles_for_size(50_000_000);
    let mut cases = vec![
        ("100k spheres in a grid".to_owned(), Case::Spheres(100_000)),
        ("100k triangles".to_owned(), Case::Triangles(100_000)),
        (
            format!("{}k triangles", fifty_megabytes / 1000),
            Case::Triangles(fifty_megabytes),
        ),
    ];
    for count in FOLDER_SCENES {
        cases.push((format!("a folder of {count} scenes"), Case::Folder(count)));
    }
    cases
}

enum Case {
    Spheres(usize),
    Triangles(usize),
    Folder(usize),
}

/// Writes case `index` at `path`. Runs in a child process: a child's peak
/// memory as `wait4` reports it starts from its parent's (the kernel
/// carries it over the exec), so the bench itself never holds a scene.
fn generate(index: usize, path: &Path) {
    match cases().swap_remove(index).1 {
        Case::Spheres(count) => std::fs::write(path, raykit_scenegen::spheres(count)),
        Case::Triangles(count) => std::fs::write(path, raykit_scenegen::triangles(count)),
        Case::Folder(count) => std::fs::create_dir(path).and_then(|()| {
            (0..count).try_for_each(|index| {
                let name = raykit_scenegen::folder_scene_name(index);
                std::fs::write(path.join(name), raykit_scenegen::folder_scene(index))
            })
        }),
    }
    .expect("write the scene");
}

/// The bytes of a scene file, or of all the files of a folder.
fn size_of(path: &Path) -> usize {
    let metadata = std::fs::metadata(path).expect("scene written");
    if metadata.is_file() {
        return metadata.len() as usize;
    }
    std::fs::read_dir(path)
        .expect("scene folder")
        .map(|entry| entry.expect("scene").metadata().expect("scene").len() as usize)
        .sum()
}

fn main() {
    if let Ok(target) = std::env::var(GENERATE_INTO) {
        let (index, path) = target.split_once(':').expect("INDEX:PATH");
        generate(index.parse().expect("a case number"), Path::new(path));
        return;
    }
    let mut binaries = vec![("", std::path::PathBuf::from(env!("CARGO_BIN_EXE_raykit")))];
    if let Some(older) = std::env::var_os(COMPARE_WITH) {
        binaries.push((" (older)", older.into()));
    }
    let myself = std::env::current_exe().expect("the bench binary");
    let dir = tempfile::tempdir().expect("temp dir");
    println!("| scene | size | median time | throughput | peak memory | memory / size |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for (index, (name, case)) in cases().iter().enumerate() {
        let path = dir.path().join(match case {
            Case::Folder(_) => format!("case{index}"),
            Case::Spheres(_) | Case::Triangles(_) => format!("case{index}.ray"),
        });
        let generated = Command::new(&myself)
            .env(GENERATE_INTO, format!("{index}:{}", path.display()))
            .status()
            .expect("the generator runs");
        assert!(generated.success(), "generating {name} failed");
        let mut runs: Vec<Vec<Measurement>> = binaries.iter().map(|_| Vec::new()).collect();
        for _ in 0..RUNS {
            for ((_, binary), runs) in binaries.iter().zip(&mut runs) {
                runs.push(run_once(binary, &path));
            }
        }
        for ((label, _), runs) in binaries.iter().zip(&mut runs) {
            report_row(&format!("{name}{label}"), size_of(&path), runs);
        }
    }
}
