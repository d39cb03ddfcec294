//! Memory of the language server over a long run of random edits: the
//! release binary driven over stdio for ten minutes (or
//! `RAYKIT_LSP_SOAK_SECONDS`), its resident memory sampled every second.
//! Run with `cargo bench -p raykit-cli --bench lsp_soak`; the figures go
//! into the README. `lsp_abuse.rs` runs a minute of the same in the tests.

#[path = "../tests/support/lsp_client.rs"]
#[allow(
    dead_code,
    reason = "shared with the integration tests, which use other parts"
)]
mod lsp_client;
#[path = "../tests/support/soak.rs"]
mod soak;

use std::time::Duration;

const SPHERES: usize = 3_000;

fn main() {
    let seconds = std::env::var("RAYKIT_LSP_SOAK_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let run = soak::soak(
        SPHERES,
        Duration::from_secs(seconds),
        Duration::from_secs(1),
    );
    let mib = |kib: u64| kib as f64 / 1024.0;
    let (first, last) = run.first_and_last_third_max();
    let samples = &run.rss_kib;
    println!(
        "{seconds} s on {SPHERES} spheres: {} edits and {} requests; resident memory {:.1} MiB \
         after the first second, {:.1} MiB at the end; the first third's max {:.1} MiB, the last \
         third's {:.1} MiB ({:.2}x); peak {:.1} MiB",
        run.edits,
        run.requests,
        mib(samples.first().copied().unwrap_or(0)),
        mib(samples.last().copied().unwrap_or(0)),
        mib(first),
        mib(last),
        last as f64 / first.max(1) as f64,
        mib(run.peak_kib),
    );
    // The trend: the largest sample of each minute.
    let minutes: Vec<String> = samples
        .chunks(60)
        .map(|minute| format!("{:.0}", mib(minute.iter().copied().max().unwrap_or(0))))
        .collect();
    println!(
        "largest resident memory of each minute, MiB: {}",
        minutes.join(", ")
    );
}
