//! `raykit fmt`. Formatting land with their issue; until then the command
//! says so and exits with 2.

use std::process::ExitCode;

use clap::Args;

#[derive(Args)]
pub struct FmtArgs {}

pub fn run(_args: &FmtArgs) -> ExitCode {
    eprintln!("error: `raykit fmt` is not available yet");
    ExitCode::from(2)
}
