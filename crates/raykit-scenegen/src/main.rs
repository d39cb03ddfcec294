use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, ValueEnum};

#[derive(Clone, Copy, ValueEnum)]
enum Kind {
    Spheres,
    Triangles,
    /// A folder of `--count` small scenes (`-o` names the folder).
    Folder,
}

/// Writes a large generated scene, or a folder of many, for benchmarks.
#[derive(Parser)]
#[command(name = "raykit-scenegen")]
struct Args {
    /// What the scene is made of.
    kind: Kind,
    /// How many objects (scenes, for a folder).
    #[arg(long, default_value_t = 100_000, conflicts_with = "megabytes")]
    count: usize,
    /// Triangles: as many as make a scene of about this many megabytes.
    #[arg(long)]
    megabytes: Option<usize>,
    /// Where to write it; standard output when omitted.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

fn main() -> std::io::Result<()> {
    let args = Args::parse();
    let scene = match args.kind {
        Kind::Spheres => raykit_scenegen::spheres(args.count),
        Kind::Triangles => raykit_scenegen::triangles(args.megabytes.map_or(args.count, |mb| {
            raykit_scenegen::triangles_for_size(mb * 1_000_000)
        })),
        Kind::Folder => {
            let Some(folder) = args.output else {
                let problem = "a folder of scenes needs -o FOLDER";
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    problem,
                ));
            };
            std::fs::create_dir_all(&folder)?;
            for index in 0..args.count {
                let name = raykit_scenegen::folder_scene_name(index);
                std::fs::write(folder.join(name), raykit_scenegen::folder_scene(index))?;
            }
            return Ok(());
        }
    };
    match args.output {
        Some(path) => std::fs::write(path, scene),
        None => std::io::stdout().lock().write_all(scene.as_bytes()),
    }
}
