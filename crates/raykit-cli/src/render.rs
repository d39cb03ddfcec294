//! `raykit render`. Rendering land with their issue; until then the command
//! says so and exits with 2.

use std::process::ExitCode;

use clap::Args;

#[derive(Args)]
pub struct RenderArgs {}

pub fn run(_args: &RenderArgs) -> ExitCode {
    eprintln!("error: `raykit render` is not available yet");
    ExitCode::from(2)
}
