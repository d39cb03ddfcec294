//! Latency of the language server as an editor feels it: the release
//! binary driven over stdio. Run with `cargo bench -p raykit-cli --bench lsp`;
//! the figures go into the README.

#[path = "../tests/support/lsp_client.rs"]
#[allow(
    dead_code,
    reason = "shared with the integration tests, which use other parts"
)]
mod lsp_client;

use std::time::{Duration, Instant};

use lsp_client::{memory_kib, position, Server};
use serde_json::json;

const URI: &str = "file:///tmp/raykit-bench/scene.ray";

fn percentile(samples: &mut [Duration], fraction: f64) -> Duration {
    samples.sort();
    samples[((samples.len() - 1) as f64 * fraction).round() as usize]
}

fn report(what: &str, mut samples: Vec<Duration>) {
    let p50 = percentile(&mut samples, 0.5);
    let p95 = percentile(&mut samples, 0.95);
    println!(
        "| {what} | {:.2} ms | {:.2} ms |",
        p50.as_secs_f64() * 1e3,
        p95.as_secs_f64() * 1e3
    );
}

fn timed(
    server: &mut Server,
    method: &str,
    params: serde_json::Value,
    runs: usize,
) -> Vec<Duration> {
    (0..runs)
        .map(|_| {
            let start = Instant::now();
            let response = server.request(method, params.clone());
            assert!(response.get("error").is_none(), "{response}");
            start.elapsed()
        })
        .collect()
}

fn main() {
    let scene = raykit_scenegen::spheres(5_000);
    let lines = scene.lines().count();
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(URI, &scene);
    server.diagnostics(URI, 1);
    println!("On a {lines}-line scene ({} KB):\n", scene.len() / 1024);
    println!("| request | p50 | p95 |\n| --- | --- | --- |");

    let edited_line = (lines - 3) as u32;
    let edits: Vec<Duration> = (2..=61_i32)
        .map(|version| {
            let start = Instant::now();
            server.notify(
                "textDocument/didChange",
                json!({"textDocument": {"uri": URI, "version": version},
                       "contentChanges": [{"range": {"start": position(edited_line, 12), "end": position(edited_line, 15)},
                                           "text": format!("{:.1}", 0.1 + f64::from(version % 9) / 10.0)}]}),
            );
            server.diagnostics(URI, version.into());
            start.elapsed()
        })
        .collect();
    report("edit → diagnostics", edits);
    let document = json!({"uri": URI});
    let at = position(edited_line, 2);
    report(
        "hover",
        timed(
            &mut server,
            "textDocument/hover",
            json!({"textDocument": document, "position": at}),
            200,
        ),
    );
    report(
        "completion",
        timed(
            &mut server,
            "textDocument/completion",
            json!({"textDocument": document, "position": at}),
            200,
        ),
    );
    report(
        "signature help",
        timed(
            &mut server,
            "textDocument/signatureHelp",
            json!({"textDocument": document, "position": position(edited_line, 14)}),
            200,
        ),
    );
    report(
        "semantic tokens (full)",
        timed(
            &mut server,
            "textDocument/semanticTokens/full",
            json!({"textDocument": document}),
            30,
        ),
    );
    server.stop();

    let large = raykit_scenegen::triangles(100_000);
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    let start = Instant::now();
    server.open(URI, &large);
    server.diagnostics(URI, 1);
    let first = start.elapsed();
    // An edit starts a new analysis; hovers meanwhile are answered from the
    // last finished one.
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2},
               "contentChanges": [{"range": {"start": position(9, 0), "end": position(9, 0)}, "text": "sphere 1 0 0 0\n"}]}),
    );
    let hovers = timed(
        &mut server,
        "textDocument/hover",
        json!({"textDocument": document, "position": position(12, 3)}),
        50,
    );
    server.diagnostics(URI, 2);
    println!(
        "\nOn the {:.1} MB generated scene: first diagnostics after {:.0} ms; peak server memory {:.0} MB.\n",
        large.len() as f64 / 1e6,
        first.as_secs_f64() * 1e3,
        memory_kib(server.child.id(), "VmHWM").map_or(f64::NAN, |kib| kib as f64 / 1024.0)
    );
    println!("| request | p50 | p95 |\n| --- | --- | --- |");
    report("hover while analysing", hovers);
    server.stop();
}
