//! A soak of the language server: random edits to a generated scene, with
//! the requests an editor sends between them, for a bounded time, while the
//! server's resident memory is sampled. Shared by the bounded test in
//! `lsp_abuse.rs` and the long run of `benches/lsp_soak.rs`.

use std::time::{Duration, Instant};

use serde_json::json;

use super::lsp_client::{memory_kib, position, Server};

pub const URI: &str = "file:///tmp/raykit-lsp-soak/scene.ray";

/// What a soak did and the memory it saw.
pub struct Soak {
    pub edits: u64,
    pub requests: u64,
    /// Resident memory in KiB, one sample per interval, in order.
    pub rss_kib: Vec<u64>,
    /// The peak resident memory of the server's whole life, in KiB.
    pub peak_kib: u64,
}

impl Soak {
    fn third(&self, which: usize) -> &[u64] {
        let third = self.rss_kib.len() / 3;
        &self.rss_kib[which * third..(which + 1) * third]
    }

    /// The largest sample of the first third of the run (warm-up and
    /// plateau) and of the last third.
    pub fn first_and_last_third_max(&self) -> (u64, u64) {
        let max = |samples: &[u64]| samples.iter().copied().max().unwrap_or(0);
        (max(self.third(0)), max(self.third(2)))
    }
}

/// A small deterministic generator, so that every soak makes the same edits.
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, bound: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 33) % bound.max(1) as u64) as usize
    }
}

fn sphere_line(random: &mut Lcg) -> String {
    let surface = if random.below(2) == 0 { "red" } else { "blue" };
    format!(
        "\tsphere {surface} 0.{} {}.{} {}.{} 0",
        1 + random.below(9),
        random.below(60) as i64 - 30,
        random.below(100),
        random.below(60) as i64 - 30,
        random.below(100)
    )
}

/// Edits `spheres` generated spheres for `length`, sampling the server's
/// memory every `interval`. Each round is a burst of edits (a sphere
/// changed, added or removed, so the scene keeps its size), the
/// diagnostics of the last, then hover, completion, inlay hints and
/// semantic tokens, as an editor asks after typing.
pub fn soak(spheres: usize, length: Duration, interval: Duration) -> Soak {
    let scene = raykit_scenegen::spheres(spheres);
    let mut lines: Vec<String> = scene.lines().map(str::to_owned).collect();
    let body_start = lines
        .iter()
        .position(|l| l.starts_with("\tsphere"))
        .unwrap();
    let mut server = Server::opened(URI, &scene);
    let pid = server.child.id();
    let mut random = Lcg(0x50a4);
    let (mut edits, mut requests, mut version) = (0, 0, 1_i64);
    let mut rss_kib = Vec::new();
    let start = Instant::now();
    let mut next_sample = start;
    let document = json!({"uri": URI});
    while start.elapsed() < length {
        for _ in 0..20 {
            let body_end = lines.len() - 1;
            let at = body_start + random.below(body_end - body_start);
            let line = at as u32;
            let (range, text) = match random.below(3) {
                0 => {
                    let new = sphere_line(&mut random);
                    let old = std::mem::replace(&mut lines[at], new.clone());
                    let end = old.chars().map(char::len_utf16).sum::<usize>() as u32;
                    ((position(line, 0), position(line, end)), new)
                }
                1 if body_end - body_start < spheres * 11 / 10 => {
                    let new = sphere_line(&mut random);
                    lines.insert(at, new.clone());
                    ((position(line, 0), position(line, 0)), new + "\n")
                }
                _ if body_end - body_start > spheres * 9 / 10 => {
                    lines.remove(at);
                    ((position(line, 0), position(line + 1, 0)), String::new())
                }
                _ => continue,
            };
            version += 1;
            edits += 1;
            server.notify(
                "textDocument/didChange",
                json!({"textDocument": {"uri": URI, "version": version},
                       "contentChanges": [{"range": {"start": range.0, "end": range.1}, "text": text}]}),
            );
        }
        server.diagnostics(URI, version);
        // Publications of older versions pile up while waiting: drop them.
        server.pending.clear();
        let line = (body_start + random.below(lines.len() - 1 - body_start)) as u32;
        let at = json!({"textDocument": document, "position": position(line, 3)});
        let visible = json!({"start": position(line, 0), "end": position(line + 40, 0)});
        for (method, params) in [
            ("textDocument/hover", at.clone()),
            ("textDocument/completion", at),
            (
                "textDocument/inlayHint",
                json!({"textDocument": document, "range": visible}),
            ),
            (
                "textDocument/semanticTokens/full",
                json!({"textDocument": document}),
            ),
        ] {
            let answer = server.request(method, params);
            assert!(answer.get("error").is_none(), "{method}: {answer}");
            requests += 1;
        }
        if Instant::now() >= next_sample {
            rss_kib.extend(memory_kib(pid, "VmRSS"));
            next_sample += interval;
        }
    }
    let peak_kib = memory_kib(pid, "VmHWM").unwrap_or(0);
    server.stop();
    Soak {
        edits,
        requests,
        rss_kib,
        peak_kib,
    }
}
