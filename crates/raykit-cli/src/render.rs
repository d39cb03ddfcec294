//! `raykit render`: analyse a scene, render it with raykit-render, and
//! write the image atomically (to a temporary file beside the target,
//! renamed over it once complete), so no partial image is ever left.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use raykit_analysis::analyze_path;
use raykit_diagnostics::Renderer;
use raykit_render::{Eye, RenderError, RenderOptions, Resources, Stereo};
use raykit_scene::Convention;

use crate::PreprocessArgs;

#[derive(Args)]
pub struct RenderArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// The image to write: PNG, or PPM when the name ends in `.ppm`.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Pixels across and up, as WIDTHxHEIGHT (instead of `screen`).
    #[arg(long, value_parser = parse_size, conflicts_with = "width")]
    pub size: Option<[u32; 2]>,
    /// Pixels across; the height follows the scene's `screen` aspect.
    #[arg(long)]
    pub width: Option<u32>,
    /// Samples per pixel along each axis (instead of `sample`).
    #[arg(long)]
    pub samples: Option<u32>,
    /// One sample, no reflections or refraction, hard shadows.
    #[arg(long)]
    pub preview: bool,
    /// Render this frame of an animation.
    #[arg(long, default_value_t = 0)]
    pub frame: u32,
    /// Render one eye of a stereo pair.
    #[arg(long, value_parser = ["left", "right"])]
    pub eye: Option<String>,
    /// Compose both eyes into one image.
    #[arg(long, value_parser = ["anaglyph"], conflicts_with = "eye")]
    pub stereo: Option<String>,
    /// The eye separation for stereo (instead of `eyesep`).
    #[arg(long)]
    pub eyesep: Option<f64>,
    /// Reproduce the rayshade 4.0 program where it departs from the Guide.
    #[arg(long, value_parser = ["guide", "rayshade4"], default_value = "guide")]
    pub compat: String,
    /// Write to the scene's `outfile` when no -o is given.
    #[arg(long)]
    pub honor_outfile: bool,
    /// The largest image, in pixels, that is rendered.
    #[arg(long, default_value_t = 1 << 26)]
    pub max_pixels: u64,
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
}

fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT"))?;
    let parse = |s: &str| match s.trim().parse::<u32>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!("`{s}` is not a positive number of pixels")),
    };
    Ok([parse(w)?, parse(h)?])
}

const EXIT_FAILED: u8 = 1;
const EXIT_TROUBLE: u8 = 2;

pub fn run(args: &RenderArgs) -> ExitCode {
    let mut options = crate::check::options(&args.preprocess, args.frame);
    if args.compat == "rayshade4" {
        options.build.convention = Convention::Rayshade4;
    }
    let analysis = match analyze_path(&args.scene, &options) {
        Ok(analysis) => analysis,
        Err(err) => {
            eprintln!("error: cannot read {}: {err}", args.scene.display());
            return ExitCode::from(EXIT_TROUBLE);
        }
    };
    let color = std::io::stderr().is_terminal();
    let report = |diagnostics: &[&raykit_diagnostics::Diagnostic]| {
        let mut renderer = Renderer::new(&analysis.db, color);
        let mut err = std::io::stderr().lock();
        for diagnostic in diagnostics {
            let _ = err.write_all(renderer.render(diagnostic).as_bytes());
        }
    };
    let errors: Vec<_> = analysis
        .diagnostics()
        .into_iter()
        .filter(|d| d.is_error())
        .collect();
    if !errors.is_empty() {
        report(&errors);
        eprintln!("error: the scene has errors; nothing rendered");
        return ExitCode::from(EXIT_FAILED);
    }
    let scene = &analysis.scene.scene;
    let Some(output) = args.output.clone().or_else(|| {
        args.honor_outfile
            .then(|| scene.render.outfile.value.as_deref().map(PathBuf::from))
            .flatten()
    }) else {
        eprintln!("error: no output file: give -o FILE");
        return ExitCode::from(EXIT_TROUBLE);
    };
    let size = args.size.or_else(|| {
        args.width.map(|width| {
            let [sx, sy] = scene.render.screen.value.map(|v| f64::from(v.max(1)));
            [
                width.max(1),
                ((f64::from(width) * sy / sx).round() as u32).max(1),
            ]
        })
    });
    let mut search_dirs: Vec<PathBuf> = args
        .scene
        .parent()
        .map(Path::to_path_buf)
        .into_iter()
        .collect();
    search_dirs.extend(args.preprocess.include_dirs.iter().cloned());
    let stereo = match (args.eye.as_deref(), args.stereo.as_deref()) {
        (Some("left"), _) => Some(Stereo::Eye(Eye::Left)),
        (Some(_), _) => Some(Stereo::Eye(Eye::Right)),
        (None, Some(_)) => Some(Stereo::Anaglyph),
        (None, None) => None,
    };
    let render_options = RenderOptions {
        size,
        samples: args.samples,
        preview: args.preview,
        stereo,
        eye_separation: args.eyesep,
        max_pixels: args.max_pixels,
        resources: Resources::new(search_dirs),
        ..RenderOptions::default()
    };
    let show_progress = std::io::stderr().is_terminal();
    let progress = |done: u32, total: u32| {
        if show_progress {
            let width = 30;
            let filled = (done as usize * width) / total.max(1) as usize;
            eprint!(
                "\r[{}{}] {done}/{total} rows",
                "#".repeat(filled),
                " ".repeat(width - filled)
            );
            if done == total {
                eprintln!();
            }
        }
    };
    let rendered = match raykit_render::render(scene, &render_options, &progress) {
        Ok(rendered) => rendered,
        Err(RenderError::Invalid(diagnostics)) => {
            report(&diagnostics.iter().collect::<Vec<_>>());
            eprintln!("error: nothing rendered");
            return ExitCode::from(EXIT_FAILED);
        }
        Err(RenderError::Cancelled) => {
            eprintln!("error: the render was cancelled");
            return ExitCode::from(EXIT_FAILED);
        }
    };
    report(&rendered.diagnostics.iter().collect::<Vec<_>>());
    let is_ppm = output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ppm"));
    let bytes = if is_ppm {
        rendered.image.encode_ppm()
    } else {
        match rendered.image.encode_png() {
            Ok(bytes) => bytes,
            Err(err) => {
                eprintln!("error: cannot encode the image: {err}");
                return ExitCode::from(EXIT_FAILED);
            }
        }
    };
    if let Err(err) = write_atomically(&output, &bytes) {
        eprintln!("error: cannot write {}: {err}", output.display());
        return ExitCode::from(EXIT_FAILED);
    }
    ExitCode::SUCCESS
}

/// Writes `bytes` to a temporary file in `path`'s folder and renames it
/// over `path`: readers see the old file or the whole new one.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "the output names no file")
    })?;
    let temporary = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = std::fs::File::create(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}
