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

pub use server::Backend;

use tower_lsp_server::{LspService, Server};

/// Serves the protocol on standard input and output until the client says
/// `exit` (or goes away).
pub fn run_stdio() -> std::io::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async {
        let (service, socket) = LspService::new(Backend::new);
        Server::new(tokio::io::stdin(), tokio::io::stdout(), socket)
            .serve(service)
            .await;
    });
    // Standard input may still be open (the client keeps it after `exit`):
    // do not wait for the runtime's blocked reader.
    runtime.shutdown_background();
    Ok(())
}
