//! `raykit rule`. Rule explanations land with their issue; until then the command
//! says so and exits with 2.

use std::process::ExitCode;

use clap::Args;

#[derive(Args)]
pub struct RuleArgs {}

pub fn run(_args: &RuleArgs) -> ExitCode {
    eprintln!("error: `raykit rule` is not available yet");
    ExitCode::from(2)
}
