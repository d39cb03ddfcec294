use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, ValueEnum};

#[derive(Clone, Copy, ValueEnum)]
enum Kind {
    Spheres,
    Triangles,
}

/// Writes a large generated scene for benchmarks.
#[derive(Parser)]
#[command(name = "raykit-scenegen")]
struct Args {
    /// What the scene is made of.
    kind: Kind,
    /// How many objects.
    #[arg(long, default_value_t = 100_000)]
    count: usize,
    /// Where to write it; standard output when omitted.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

fn main() -> std::io::Result<()> {
    let args = Args::parse();
    let scene = match args.kind {
        Kind::Spheres => raykit_scenegen::spheres(args.count),
        Kind::Triangles => raykit_scenegen::triangles(args.count),
    };
    match args.output {
        Some(path) => std::fs::write(path, scene),
        None => std::io::stdout().lock().write_all(scene.as_bytes()),
    }
}
