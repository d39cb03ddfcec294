//! Render times: each rayshade 4.0 example at 256 x 256 with its own
//! sampling and with `--preview`, a 128 x 128 preview, and large generated
//! scenes; each the fastest of a few runs, from the scene's text to the
//! finished image (preprocess, parse, build, lowering, BVH, tracing), in
//! process. Then the process's peak memory.
//!
//! Run with `cargo bench -p raykit-render --bench render`; the table goes
//! into the README. With `RAYSHADE` naming a rayshade 4.0 binary, each
//! example is also rendered by rayshade (`-R 256 256`, from the examples'
//! folder, start-up included), alternating run by run with raykit's, and
//! the speed-up is taken from those times: this machine's speed varies
//! through the day, and only times taken side by side compare.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};
use raykit_render::{render, RenderOptions, Resources};

const EXAMPLES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/scenes/rayshade4-examples"
);
const RENDERS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/reference/renders"
);
const RUNS: usize = 3;

/// rayshade 4.0's own times on this kind of machine (ms, 256 x 256), from
/// the reference renders' README: the comparison when no rayshade binary
/// is at hand.
const RAYSHADE_RECORDED: &[(&str, u32)] = &[
    ("mtv", 1109),
    ("glass", 845),
    ("solids", 306),
    ("pool", 172),
    ("ashtray", 143),
    ("csg", 130),
    ("blob", 110),
    ("balls", 99),
    ("planet", 58),
];

/// The fastest of [`RUNS`] runs.
fn fastest(mut run: impl FnMut() -> Duration) -> Duration {
    (0..RUNS).map(|_| run()).min().expect("runs")
}

fn render_once(name: &str, text: &[u8], path: Option<&Path>, size: u32, preview: bool) -> Duration {
    let start = Instant::now();
    let mut options = AnalysisOptions {
        keep_syntax: false,
        ..Default::default()
    };
    let testcard = Path::new(RENDERS).join("assets/testcard.img");
    options.preprocess.defines = vec![("IMAGEFILE".into(), Some(testcard.display().to_string()))];
    let analysis = analyze(
        name,
        path.map(Path::to_path_buf),
        text.to_vec(),
        &options,
        &DiskLoader,
    );
    let render_options = RenderOptions {
        size: Some([size, size]),
        preview,
        resources: Resources::new(vec![PathBuf::from(EXAMPLES)]),
        ..Default::default()
    };
    render(&analysis.scene.scene, &render_options, &|_, _| {}).expect("renders");
    start.elapsed()
}

/// One rayshade 4.0 run of an example at 256 x 256, as the reference
/// renders were made (`-P` hands the `IMAGEFILE` macro to its cpp).
fn rayshade_once(binary: &Path, name: &str) -> Duration {
    let testcard = Path::new(RENDERS).join("assets/testcard.img");
    let out = std::env::temp_dir().join("raykit-bench-rayshade.img");
    let start = Instant::now();
    let status = Command::new(binary)
        .current_dir(EXAMPLES)
        .args(["-R", "256", "256", "-P"])
        .arg(format!("-DIMAGEFILE={}", testcard.display()))
        .arg("-O")
        .arg(&out)
        .arg(format!("{name}.ray"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("rayshade starts");
    assert!(status.success(), "rayshade failed on {name}.ray");
    start.elapsed()
}

/// A wavy surface of `n` x `n` quads, two triangles each, seen from above.
/// (raykit-scenegen's random triangles each span the whole scene, which
/// measures nothing a renderer meets.)
fn mesh(n: usize) -> String {
    use std::fmt::Write;
    let mut out = String::from(
        "eyep 0 -14 12 lookp 0 0 0 fov 40\nlight 1 directional 1 -1 2\nsurface red ambient .1 0 0 diffuse .8 .1 .1 specular .3 .3 .3 specpow 20\n",
    );
    let point = |i: usize, j: usize| {
        let (x, y) = (
            i as f64 / n as f64 * 16.0 - 8.0,
            j as f64 / n as f64 * 16.0 - 8.0,
        );
        (x, y, (x * 0.8).sin() * (y * 0.8).cos())
    };
    for j in 0..n {
        for i in 0..n {
            let [a, b, c, d] = [
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            ];
            for [p, q, r] in [[a, b, c], [a, c, d]] {
                let _ = writeln!(
                    out,
                    "triangle red {} {} {} {} {} {} {} {} {}",
                    p.0, p.1, p.2, q.0, q.1, q.2, r.0, r.1, r.2
                );
            }
        }
    }
    out
}

fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

fn ms(d: Duration) -> String {
    format!("{:.0}", d.as_secs_f64() * 1000.0)
}

fn main() {
    let mut names: Vec<String> = std::fs::read_dir(EXAMPLES)
        .expect("the examples")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".ray") && !n.ends_with(".def.ray"))
        .map(|n| n.trim_end_matches(".ray").to_owned())
        .collect();
    names.sort();
    let rayshade = std::env::var_os("RAYSHADE").map(PathBuf::from);
    let theirs_column = match rayshade {
        Some(_) => "rayshade 4.0 here, side by side (ms)",
        None => "rayshade 4.0, recorded (ms)",
    };
    println!("| scene | 256 px, own sampling (ms) | {theirs_column} | speed-up | 256 px preview (ms) | 128 px preview (ms) |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for name in &names {
        let path = Path::new(EXAMPLES).join(format!("{name}.ray"));
        let text = std::fs::read(&path).expect("readable");
        let recorded = RAYSHADE_RECORDED.iter().find(|(n, _)| n == name);
        let (full, theirs) = match (&rayshade, recorded) {
            (Some(binary), Some(_)) => {
                let (mut ours, mut theirs) = (Duration::MAX, Duration::MAX);
                for _ in 0..RUNS {
                    ours = ours.min(render_once(name, &text, Some(&path), 256, false));
                    theirs = theirs.min(rayshade_once(binary, name));
                }
                (ours, Some(theirs.as_secs_f64() * 1000.0))
            }
            (None, Some((_, recorded))) => (
                fastest(|| render_once(name, &text, Some(&path), 256, false)),
                Some(f64::from(*recorded)),
            ),
            (_, None) => (
                fastest(|| render_once(name, &text, Some(&path), 256, false)),
                None,
            ),
        };
        let preview = fastest(|| render_once(name, &text, Some(&path), 256, true));
        let small = fastest(|| render_once(name, &text, Some(&path), 128, true));
        let (theirs, speedup) = match theirs {
            Some(t) => (
                format!("{t:.0}"),
                format!("{:.1}x", t / (full.as_secs_f64() * 1000.0)),
            ),
            None => ("".into(), "".into()),
        };
        println!(
            "| {name} | {} | {theirs} | {speedup} | {} | {} |",
            ms(full),
            ms(preview),
            ms(small)
        );
    }
    println!();
    println!("| generated scene | 256 px (ms) | 256 px preview (ms) |");
    println!("| --- | --- | --- |");
    for (label, text) in [
        ("10,000 spheres", raykit_scenegen::spheres(10_000)),
        ("100,352 triangles (a mesh)", mesh(224)),
    ] {
        let full = fastest(|| render_once(label, text.as_bytes(), None, 256, false));
        let preview = fastest(|| render_once(label, text.as_bytes(), None, 256, true));
        println!("| {label} | {} | {} |", ms(full), ms(preview));
    }
    println!();
    println!("peak memory of the whole run: {:.0} MiB", peak_rss_mib());
}
