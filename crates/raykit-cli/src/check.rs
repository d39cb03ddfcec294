//! `raykit check`: analyse each file, print every diagnostic, sum up.

use std::io::{IsTerminal, Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use raykit_analysis::{analyze, analyze_path, AnalysisOptions, DiskLoader};
use raykit_diagnostics::{Renderer, Severity};

use crate::PreprocessArgs;

#[derive(Args)]
pub struct CheckArgs {
    /// Scene files; `-` for standard input.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
    /// Evaluate animated values at this frame.
    #[arg(long, default_value_t = 0)]
    pub frame: u32,
    /// Colour the reports: auto (when writing to a terminal), always or never.
    #[arg(long, default_value = "auto", value_parser = ["auto", "always", "never"])]
    pub color: String,
}

/// Exit codes: 0 no errors, 1 errors found, 2 a file could not be read or
/// the arguments were wrong.
const EXIT_FINDINGS: u8 = 1;
const EXIT_TROUBLE: u8 = 2;

pub fn options(preprocess: &PreprocessArgs, frame: u32) -> AnalysisOptions {
    let mut options = AnalysisOptions::default();
    options.preprocess.defines = preprocess
        .defines
        .iter()
        .map(|define| match define.split_once('=') {
            Some((name, value)) => (name.to_owned(), Some(value.to_owned())),
            None => (define.clone(), None),
        })
        .collect();
    options.preprocess.include_dirs = preprocess.include_dirs.clone();
    options.build.frame = frame;
    options.keep_tokens = false;
    options
}

#[derive(Default)]
struct Tally {
    errors: usize,
    warnings: usize,
    files: usize,
    unreadable: usize,
}

pub fn run(args: &CheckArgs) -> ExitCode {
    let options = options(&args.preprocess, args.frame);
    let color = match args.color.as_str() {
        "always" => true,
        "never" => false,
        _ => std::io::stdout().is_terminal(),
    };
    let mut tally = Tally::default();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for (index, path) in args.paths.iter().enumerate() {
        let analysis = if path.as_os_str() == "-" {
            let mut bytes = Vec::new();
            if let Err(err) = std::io::stdin().read_to_end(&mut bytes) {
                eprintln!("error: cannot read standard input: {err}");
                tally.unreadable += 1;
                continue;
            }
            let cwd = std::env::current_dir().ok().map(|dir| dir.join("<stdin>"));
            analyze("<stdin>", cwd, bytes, &options, &DiskLoader)
        } else {
            match analyze_path(path, &options) {
                Ok(analysis) => analysis,
                Err(err) => {
                    eprintln!("error: cannot read {}: {err}", path.display());
                    tally.unreadable += 1;
                    continue;
                }
            }
        };
        tally.files += 1;
        let mut renderer = Renderer::new(&analysis.db, color);
        for diagnostic in analysis.diagnostics() {
            match diagnostic.severity {
                Severity::Error => tally.errors += 1,
                Severity::Warning => tally.warnings += 1,
                Severity::Info | Severity::Hint => {}
            }
            let _ = write!(out, "{}", renderer.render(diagnostic));
        }
        drop(renderer);
        if index + 1 == args.paths.len() {
            // The process ends next: freeing a large scene piece by piece
            // would only delay the exit.
            std::mem::forget(analysis);
        }
    }
    let _ = writeln!(
        out,
        "{} in {} {}",
        summary(tally.errors, tally.warnings),
        tally.files,
        if tally.files == 1 { "file" } else { "files" }
    );
    if tally.unreadable > 0 {
        ExitCode::from(EXIT_TROUBLE)
    } else if tally.errors > 0 {
        ExitCode::from(EXIT_FINDINGS)
    } else {
        ExitCode::SUCCESS
    }
}

fn summary(errors: usize, warnings: usize) -> String {
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    format!(
        "{}, {}",
        plural(errors, "error"),
        plural(warnings, "warning")
    )
}
