//! The language server. It keeps the open documents and the last finished
//! analysis of each, and maps every request onto a library call
//! (`raykit-analysis`, `raykit-ide`); it owns no language logic.
//!
//! Edits never wait for analysis: each edit starts a fresh analysis on a
//! blocking thread, and a result is kept only if no newer edit arrived
//! meanwhile (newest wins). A request waits, cancellably, for the analysis
//! of every change sent before it, so no answer comes from older text; once
//! that analysis exists it is answered at once.

mod confine;
mod convert;
mod server;
mod transport;

pub use server::Backend;

use std::future::{poll_fn, Future};
use std::pin::pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::task::Poll;

use tokio::sync::Notify;
use tower_lsp_server::{LspService, Server};

/// When set, the server offers `raykit/panicForTesting`, a request whose
/// handler panics: the tests use it to show that a failing request costs
/// only an error response.
pub const FAULT_INJECTION: &str = "RAYKIT_LSP_FAULT_INJECTION";

/// How a session ended, which the protocol makes the process's status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SessionEnd {
    /// The client asked for `shutdown` first: status 0.
    ShutDown,
    /// The client said `exit` without `shutdown`, or went away: status 1.
    Abandoned,
}

/// Serves the protocol on standard input and output until the client says
/// `exit` or goes away (closes either stream). The caller should end the
/// process soon after: a reader may still be blocked on standard input.
pub fn run_stdio() -> std::io::Result<SessionEnd> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    let shut_down = Arc::new(AtomicBool::new(false));
    let backend_shut_down = shut_down.clone();
    runtime.block_on(async {
        let mut builder = LspService::build(move |client| Backend::new(client, backend_shut_down))
            .custom_method(transport::INVALID_MESSAGE, Backend::invalid_message)
            .custom_method("raykit/ruleExplanation", Backend::rule_explanation);
        if std::env::var_os(FAULT_INJECTION).is_some() {
            builder = builder.custom_method("raykit/panicForTesting", Backend::panic_for_testing);
        }
        let (service, socket) = builder.finish();
        let output_closed = Arc::new(Notify::new());
        let serving = Server::new(
            transport::checked(tokio::io::stdin()),
            transport::Output::new(tokio::io::stdout(), output_closed.clone()),
            socket,
        )
        .serve(service);
        let client_gone = output_closed.notified();
        let (mut serving, mut client_gone) = (pin!(serving), pin!(client_gone));
        poll_fn(|cx| match serving.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(()),
            Poll::Pending => client_gone.as_mut().poll(cx),
        })
        .await;
    });
    // Standard input may still be open (the client keeps it after `exit`):
    // do not wait for the runtime's blocked reader, nor for an analysis or
    // preview still running on a blocking thread.
    runtime.shutdown_background();
    Ok(if shut_down.load(Ordering::Relaxed) {
        SessionEnd::ShutDown
    } else {
        SessionEnd::Abandoned
    })
}
