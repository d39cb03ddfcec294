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
    /// Print a completion script for a shell, e.g. `raykit completions
    /// bash > /etc/bash_completion.d/raykit`.
    Completions {
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff), e.g. `raykit man > raykit.1`.
    Man,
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

/// Whether the user asked for no colour anywhere (https://no-color.org):
/// `NO_COLOR` set and not empty. An explicit `--color always` still wins.
pub fn no_color() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|value| !value.is_empty())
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
        Command::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "raykit", &mut std::io::stdout());
            ExitCode::SUCCESS
        }
        Command::Man => {
            let page = clap_mangen::Man::new(<Cli as clap::CommandFactory>::command());
            match page.render(&mut std::io::stdout()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) => {
                    eprintln!("error: cannot write the manual page: {err}");
                    ExitCode::from(2)
                }
            }
        }
    }
}
