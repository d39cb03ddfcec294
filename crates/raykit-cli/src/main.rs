//! `raykit`: one binary, a thin layer over the library crates.

mod check;
mod files;
mod fmt;
mod lsp;
mod memory;
mod render;
mod report;
mod rule;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

#[derive(Parser)]
#[command(name = "raykit", version, about = "Tools for Rayshade 4.0 scene files")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Report every problem in scene files (`-` reads standard input).
    Check(check::CheckArgs),
    /// Format scene files in the canonical style.
    Fmt(fmt::FmtArgs),
    /// Render a scene to an image.
    Render(render::RenderArgs),
    /// Explain a lint rule, or list them all.
    Rule(rule::RuleArgs),
    /// Run the language server on standard input and output.
    Lsp,
}

/// What the preprocessor is told, as cpp would be.
#[derive(Args, Clone, Default)]
pub struct PreprocessArgs {
    /// Define a macro: NAME or NAME=VALUE (as cpp's -D).
    #[arg(short = 'D', value_name = "NAME[=VALUE]")]
    pub defines: Vec<String>,
    /// Search DIR for #include files.
    #[arg(short = 'I', value_name = "DIR")]
    pub include_dirs: Vec<PathBuf>,
}

impl PreprocessArgs {
    /// What the command line lays over `raykit.toml`.
    pub fn overrides(&self, frame: u32) -> raykit_settings::Overrides {
        raykit_settings::Overrides {
            include_dirs: self.include_dirs.clone(),
            defines: self.defines.clone(),
            frame: Some(frame),
            convention: None,
        }
    }
}

fn main() -> ExitCode {
    memory::set_up();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            let usage = err.use_stderr();
            let _ = err.print();
            return if usage {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Fmt(args) => fmt::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Rule(args) => rule::run(&args),
        Command::Lsp => lsp::run(),
    }
}
