//! `raykit render`: analyse a scene, render it with raykit-render, and
//! write the image atomically (to a temporary file beside the target,
//! renamed over it once complete), so no partial image is ever left.
//! The render time limit cancels the render through its cancel token.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

use clap::Args;
use raykit_analysis::{analyze, DiskLoader};
use raykit_diagnostics::{Diagnostic, Renderer};
use raykit_render::{Eye, OutputFormat, RenderError, RenderOptions, Resources, Stereo};
use raykit_scene::Convention;

use crate::PreprocessArgs;

#[derive(Args)]
pub struct RenderArgs {
    /// The scene file; `-` reads standard input.
    pub scene: PathBuf,
    /// The file standard input stands for: named in messages, and where
    /// its includes, data files and raykit.toml are looked for.
    #[arg(long, value_name = "NAME")]
    pub stdin_filename: Option<PathBuf>,
    /// The image to write, in the format its name says: PNG, PPM, JPEG
    /// (`.jpg`, `.jpeg`) or BMP; `-` writes a PNG to standard output.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Pixels across and up, as WIDTHxHEIGHT (instead of `screen`).
    #[arg(long, value_parser = parse_size, conflicts_with = "width")]
    pub size: Option<[u32; 2]>,
    /// Pixels across; the height follows the scene's `screen` aspect.
    #[arg(long)]
    pub width: Option<u32>,
    /// Samples per pixel along each axis (instead of `sample`), 1 to 32.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=32))]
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
    /// Where the User's Guide and the rayshade 4.0 program differ, draw
    /// what the program draws (`rayshade4`, the default: every scene was
    /// tuned by its pictures) or what the Guide documents (`guide`).
    #[arg(long, value_enum)]
    pub convention: Option<ConventionArg>,
    /// The old name of --convention.
    #[arg(long, value_enum, hide = true, conflicts_with = "convention")]
    pub compat: Option<ConventionArg>,
    /// Write to the scene's `outfile` when no -o is given.
    #[arg(long)]
    pub honor_outfile: bool,
    /// The largest image, in pixels, that is rendered (instead of
    /// `limits.max-pixels` in raykit.toml; default 67108864).
    #[arg(long)]
    pub max_pixels: Option<u64>,
    /// Give up after this many seconds, writing nothing (instead of
    /// `limits.render-time` in raykit.toml; default 600).
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    pub timeout: Option<Duration>,
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum ConventionArg {
    Guide,
    Rayshade4,
}

impl RenderArgs {
    fn convention(&self) -> Convention {
        if self.compat.is_some() {
            eprintln!("warning: `--compat` is deprecated; it is now `--convention`");
        }
        match self.convention.or(self.compat) {
            Some(ConventionArg::Guide) => Convention::Guide,
            Some(ConventionArg::Rayshade4) | None => Convention::Rayshade4,
        }
    }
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

fn parse_seconds(text: &str) -> Result<Duration, String> {
    match text.trim().parse::<f64>().map(Duration::try_from_secs_f64) {
        Ok(Ok(duration)) if !duration.is_zero() => Ok(duration),
        _ => Err(format!("`{text}` is not a positive number of seconds")),
    }
}

const EXIT_FAILED: u8 = 1;
const EXIT_TROUBLE: u8 = 2;

pub fn run(args: &RenderArgs) -> ExitCode {
    let started = Instant::now();
    crate::files::hold_interrupts_during_writes();
    let overrides = raykit_settings::Overrides {
        convention: Some(args.convention()),
        ..args.preprocess.overrides(args.frame)
    };
    let from_stdin = args.scene.as_os_str() == "-";
    let (name, located) = if from_stdin {
        crate::files::stdin_location(args.stdin_filename.as_deref())
    } else {
        (args.scene.display().to_string(), Some(args.scene.clone()))
    };
    let config_start = located.clone().unwrap_or_else(|| PathBuf::from("."));
    let loaded = raykit_settings::Workspace::new(overrides).for_scene(&config_start);
    let settings = match &loaded {
        Ok(settings) => settings,
        Err(problem) => {
            eprintln!("error: {}", problem.trim_end());
            return ExitCode::from(EXIT_TROUBLE);
        }
    };
    let time_limit = args.timeout.unwrap_or_else(|| settings.render_time());
    let max_pixels = args.max_pixels.unwrap_or_else(|| settings.max_pixels());
    let mut options = settings.analysis.clone();
    options.keep_syntax = false;
    let limit = options.preprocess.limits.max_file_size;
    let bytes = if from_stdin {
        crate::files::read_stdin(limit)
    } else {
        crate::files::read_scene(&args.scene, limit)
    };
    let analysis = match bytes {
        Ok(bytes) => analyze(&name, located.clone(), bytes, &options, &DiskLoader),
        Err(problem) => {
            eprintln!("error: {problem}");
            return ExitCode::from(EXIT_TROUBLE);
        }
    };
    let color = std::io::stderr().is_terminal();
    let report = |diagnostics: &[&raykit_diagnostics::Diagnostic]| {
        let mut renderer = Renderer::new(&analysis.db, color);
        let mut err = std::io::stderr().lock();
        for diagnostic in diagnostics {
            // A problem of the options, not of the scene (a stereo render
            // without a separation, an image too large), has no place in
            // the file to point at.
            if diagnostic.span == raykit_span::Span::default() {
                let _ = writeln!(err, "error: {}", diagnostic.message);
                for note in &diagnostic.notes {
                    let _ = writeln!(err, "  note: {note}");
                }
                continue;
            }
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
    // Standard output gets a PNG; a file what its name says, or nothing.
    let format = if output.as_os_str() == "-" {
        Some(OutputFormat::Png)
    } else {
        OutputFormat::of_name(&output)
    };
    let Some(format) = format else {
        eprintln!(
            "error: cannot write {}: raykit writes {}",
            output.display(),
            OutputFormat::NAMES
        );
        return ExitCode::from(EXIT_TROUBLE);
    };
    let frames = scene.animation.frames.value;
    if i64::from(args.frame) >= i64::from(frames.max(1)) {
        eprintln!(
            "warning: frame {} is past the scene's last, {} (`frames {frames}`); its time is extrapolated",
            args.frame,
            frames.max(1) - 1
        );
    }
    let size = args.size.or_else(|| {
        args.width.map(|width| {
            let [sx, sy] = scene.render.screen.value.map(|v| f64::from(v.max(1)));
            [
                width.max(1),
                ((f64::from(width) * sy / sx).round() as u32).max(1),
            ]
        })
    });
    let search = settings.data_search(located.as_deref());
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
        max_pixels,
        resources: Resources::new(search),
        ..RenderOptions::default()
    };
    // One bar for the whole render, on a terminal only: each eye's trace
    // reports its own rows from 0 (a first sample of each, then the
    // strata), so an anaglyph's second eye goes on where the first ended.
    let eyes: u64 = if stereo == Some(Stereo::Anaglyph) {
        2
    } else {
        1
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        indicatif::ProgressBar::new(0).with_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {percent:>3}% of the rows, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        )
    });
    let traced = std::sync::atomic::AtomicU64::new(0);
    let progress = |done: u32, total: u32| {
        let Some(bar) = &bar else {
            return;
        };
        bar.set_length(eyes * u64::from(total));
        let eye = traced.load(std::sync::atomic::Ordering::Relaxed) / u64::from(total.max(1));
        let at = eye * u64::from(total) + u64::from(done);
        traced.fetch_max(at, std::sync::atomic::Ordering::Relaxed);
        if at > bar.position() {
            bar.set_position(at);
        }
    };
    let rendered = render_within(
        started + time_limit,
        &render_options,
        |options: &RenderOptions| raykit_render::render(scene, options, &progress),
    );
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let rendered = match rendered {
        Ok(rendered) => rendered,
        Err(RenderError::Invalid(diagnostics)) => {
            let diagnostics: Vec<Diagnostic> =
                diagnostics.into_iter().map(name_the_pixel_limit).collect();
            report(&diagnostics.iter().collect::<Vec<_>>());
            eprintln!("error: nothing rendered");
            return ExitCode::from(EXIT_FAILED);
        }
        // Nothing else cancels a render from the command line.
        Err(RenderError::Cancelled) => {
            eprintln!(
                "error: the render time limit ({} s, `--timeout` or `limits.render-time` in raykit.toml) was reached; nothing written",
                time_limit.as_secs_f64()
            );
            return ExitCode::from(EXIT_FAILED);
        }
    };
    let bytes = match rendered.image.encode(format) {
        Ok(bytes) => bytes,
        Err(err) => {
            eprintln!("error: cannot encode the image: {err}");
            return ExitCode::from(EXIT_FAILED);
        }
    };
    let written = if output.as_os_str() == "-" {
        std::io::stdout().lock().write_all(&bytes)
    } else {
        crate::files::write_atomically(&output, &bytes)
    };
    if let Err(err) = written {
        eprintln!("error: cannot write {}: {err}", output.display());
        return ExitCode::from(EXIT_TROUBLE);
    }
    ExitCode::SUCCESS
}

/// Runs `render` with a timer that cancels it through the options'
/// cancel token once `deadline` has passed. The timer ends with the render.
fn render_within<T>(
    deadline: Instant,
    options: &RenderOptions,
    render: impl FnOnce(&RenderOptions) -> T,
) -> T {
    let (finished, finished_seen) = mpsc::channel::<()>();
    let cancel = options.cancel.clone();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            let remaining = deadline.saturating_duration_since(Instant::now());
            if finished_seen.recv_timeout(remaining) == Err(RecvTimeoutError::Timeout) {
                cancel.cancel();
            }
        });
        let result = render(options);
        drop(finished);
        result
    })
}

/// The renderer's image size error, with the two ways to raise the limit.
fn name_the_pixel_limit(diagnostic: Diagnostic) -> Diagnostic {
    if diagnostic.code == "image-too-large" {
        diagnostic.with_note("the limit is --max-pixels or `limits.max-pixels` in raykit.toml")
    } else {
        diagnostic
    }
}
