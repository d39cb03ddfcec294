//! `raykit`: one binary, a thin layer over the library crates.

mod check;
mod files;
mod fmt;
mod lsp;
mod render;
mod report;
mod rule;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

// A scene is many small syntax-tree and scene nodes; mimalloc allocates
// and frees them markedly faster than the system allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (the same in its v2 and v3 headers;
/// the Rust bindings do not name it).
const MIMALLOC_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// By default mimalloc keeps freed pages for a while before it gives them
/// back, so memory freed while a large scene is parsed (growing vectors,
/// temporary argument lists) still counts when the syntax tree peaks:
/// about a sixth of the peak on the 12 MB benchmark scene.
fn return_freed_memory_at_once() {
    // SAFETY: sets a plain integer option; mimalloc reads it when it next
    // decides whether to purge.
    unsafe { libmimalloc_sys::mi_option_set(MIMALLOC_PURGE_DELAY, 0) };
}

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

fn main() -> ExitCode {
    return_freed_memory_at_once();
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
