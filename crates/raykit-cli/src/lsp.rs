//! `raykit lsp`: the language server over standard input and output.

use std::process::ExitCode;

pub fn run() -> ExitCode {
    match raykit_lsp::run_stdio() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: cannot start the language server: {err}");
            ExitCode::from(2)
        }
    }
}
