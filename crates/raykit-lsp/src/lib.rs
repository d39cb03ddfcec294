//! The language server. It keeps the open documents and the last finished
//! analysis of each, and maps every request onto a library call
//! (`raykit-analysis`, `raykit-ide`); it owns no language logic.
//!
//! Edits never wait for analysis: each edit starts a fresh analysis on a
//! blocking thread, and a result is kept only if no newer edit arrived
//! meanwhile (newest wins). Requests are answered from the last finished
//! analysis.

mod convert;
mod server;
mod transport;

pub use server::Backend;

use tower_lsp_server::{LspService, Server};

/// When set, the server offers `raykit/panicForTesting`, a request whose
/// handler panics: the tests use it to show that a failing request costs
/// only an error response.
pub const FAULT_INJECTION: &str = "RAYKIT_LSP_FAULT_INJECTION";

/// Serves the protocol on standard input and output until the client says
/// `exit` (or goes away).
pub fn run_stdio() -> std::io::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async {
        let mut builder = LspService::build(Backend::new)
            .custom_method(transport::INVALID_MESSAGE, Backend::invalid_message)
            .custom_method("raykit/ruleExplanation", Backend::rule_explanation);
        if std::env::var_os(FAULT_INJECTION).is_some() {
            builder = builder.custom_method("raykit/panicForTesting", Backend::panic_for_testing);
        }
        let (service, socket) = builder.finish();
        Server::new(
            transport::checked(tokio::io::stdin()),
            tokio::io::stdout(),
            socket,
        )
        .serve(service)
        .await;
    });
    // Standard input may still be open (the client keeps it after `exit`):
    // do not wait for the runtime's blocked reader.
    runtime.shutdown_background();
    Ok(())
}
