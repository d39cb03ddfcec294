//! `raykit lsp`: the language server over standard input and output.

use std::process::ExitCode;

use raykit_lsp::SessionEnd;

pub fn run() -> ExitCode {
    match raykit_lsp::run_stdio() {
        Ok(SessionEnd::ShutDown) => ExitCode::SUCCESS,
        Ok(SessionEnd::Abandoned) => ExitCode::FAILURE,
        Err(err) => {
            eprintln!("error: cannot start the language server: {err}");
            ExitCode::from(2)
        }
    }
}
