//! `raykit`: one binary, a thin layer over the library crates.

mod check;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

// A scene is many small syntax-tree and scene nodes; mimalloc allocates
// and frees them markedly faster than the system allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(name = "raykit", version, about = "Tools for Rayshade 4.0 scene files")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Report every problem in scene files (`-` reads standard input).
    Check(CheckArgs),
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

fn main() -> ExitCode {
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
    }
}
