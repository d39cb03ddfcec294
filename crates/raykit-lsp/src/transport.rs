//! Guards around the protocol library's reader and writer.
//!
//! tower-lsp-server stops reading at the first message it cannot decode
//! (tokio-util's framed reader ends its stream after an error), so one
//! malformed message would end the session. Here every message is framed
//! and checked first: well-formed ones pass through unchanged; anything
//! else becomes a `raykit/invalidMessage` request, which the server answers
//! with a JSON-RPC error (a parse error, or an invalid request carrying the
//! message's own id when it has one), and reading goes on.
//!
//! The library also goes on reading after its output fails, so a client
//! that closes the server's standard output but not its input would keep
//! the server alive for ever: [`Output`] reports the first failed write.

use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};

use tokio::io::{
    AsyncBufRead, AsyncBufReadExt, AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, BufReader,
    DuplexStream,
};
use tokio::sync::Notify;
use tower_lsp_server::jsonrpc::{Request, Response};

/// Messages larger than this are refused (and skipped) rather than read.
pub const MAX_MESSAGE_BYTES: usize = 64 << 20;

/// A header line is a few dozen bytes; of a longer one only this much is
/// kept, so a client that never sends a newline cannot fill the memory.
const MAX_HEADER_LINE_BYTES: usize = 4096;

pub const INVALID_MESSAGE: &str = "raykit/invalidMessage";

/// The `kind` parameter of [`INVALID_MESSAGE`]: what JSON-RPC calls the
/// fault, which picks the error code of the answer.
pub const PARSE_ERROR: &str = "parse";
pub const INVALID_REQUEST: &str = "request";
pub const METHOD_NOT_FOUND: &str = "method";

/// Reads `input` and returns what the protocol library should read.
pub fn checked(input: impl AsyncRead + Unpin + Send + 'static) -> DuplexStream {
    let (reader, writer) = tokio::io::duplex(1 << 16);
    tokio::spawn(forward(BufReader::new(input), writer));
    reader
}

/// A message the library cannot take, and the answer it deserves.
struct Fault {
    kind: &'static str,
    problem: String,
    /// The message's own id when it has a usable one, so that a client
    /// waiting on that request gets its answer; else `null`, as JSON-RPC
    /// says for a message whose id cannot be read.
    id: serde_json::Value,
}

impl Fault {
    fn parse(problem: String) -> Fault {
        Fault {
            kind: PARSE_ERROR,
            problem,
            id: serde_json::Value::Null,
        }
    }
}

async fn write_frame(output: &mut DuplexStream, body: &[u8]) -> io::Result<()> {
    output
        .write_all(format!("Content-Length: {}\r\n\r\n", body.len()).as_bytes())
        .await?;
    output.write_all(body).await
}

async fn report(output: &mut DuplexStream, fault: Fault) -> io::Result<()> {
    let request = serde_json::json!({
        "jsonrpc": "2.0",
        "id": fault.id,
        "method": INVALID_MESSAGE,
        "params": { "problem": fault.problem, "kind": fault.kind },
    });
    write_frame(output, request.to_string().as_bytes()).await
}

async fn forward<R: AsyncRead + Unpin>(mut input: BufReader<R>, mut output: DuplexStream) {
    // Ends when the client closes its side (possibly mid-message) or the
    // server stops reading; dropping `output` then ends the session.
    let _ = forward_messages(&mut input, &mut output).await;
}

/// One header line without its line break, of which at most
/// [`MAX_HEADER_LINE_BYTES`] are kept; `None` at the end of the input.
async fn read_header_line<R: AsyncBufRead + Unpin>(input: &mut R) -> io::Result<Option<Vec<u8>>> {
    let mut line = Vec::new();
    let mut read_any = false;
    loop {
        let available = input.fill_buf().await?;
        if available.is_empty() {
            return Ok(read_any.then_some(line));
        }
        read_any = true;
        let (used, complete) = match available.iter().position(|&b| b == b'\n') {
            Some(newline) => (newline + 1, true),
            None => (available.len(), false),
        };
        let room = MAX_HEADER_LINE_BYTES.saturating_sub(line.len());
        line.extend_from_slice(&available[..used.min(room)]);
        input.consume(used);
        if complete {
            while matches!(line.last(), Some(b'\n' | b'\r')) {
                line.pop();
            }
            return Ok(Some(line));
        }
    }
}

/// The value of a `Content-Length` header in `line`. The header is looked
/// for anywhere in the line: after a message whose length was wrong, the
/// rest of its body runs into the next message's header, and this is how
/// reading finds its feet again (the broken message was reported already).
fn content_length(line: &str) -> Option<Option<usize>> {
    const NAME: &str = "content-length:";
    let at = line.to_ascii_lowercase().rfind(NAME)?;
    Some(line[at + NAME.len()..].trim().parse().ok())
}

/// Whether tower-lsp-server can take `body`, judged as it judges it: UTF-8,
/// then a JSON-RPC request, notification or response.
fn check_message(body: &[u8]) -> Result<(), Fault> {
    if let Err(error) = std::str::from_utf8(body) {
        return Err(Fault::parse(format!(
            "a message that is not UTF-8: {error}"
        )));
    }
    let error = match serde_json::from_slice::<Request>(body) {
        // The library drops requests for unknown `$/` methods without an
        // answer, which the protocol forbids; none is known here.
        Ok(request) if request.id().is_some() && request.method().starts_with("$/") => {
            return Err(Fault {
                kind: METHOD_NOT_FOUND,
                problem: format!("no request `{}`", request.method()),
                id: serde_json::to_value(request.id()).unwrap_or_default(),
            })
        }
        Ok(_) => return Ok(()),
        Err(error) => error,
    };
    if serde_json::from_slice::<Response>(body).is_ok() {
        return Ok(());
    }
    if !error.is_data() {
        return Err(Fault::parse(format!("a message that is not JSON: {error}")));
    }
    let id = serde_json::from_slice::<serde_json::Value>(body)
        .ok()
        .and_then(|message| message.get("id").cloned())
        .filter(|id| id.is_i64() || id.is_string())
        .unwrap_or_default();
    Err(Fault {
        kind: INVALID_REQUEST,
        problem: format!("a message that is not a JSON-RPC 2.0 request or response: {error}"),
        id,
    })
}

async fn forward_messages<R: AsyncRead + Unpin>(
    input: &mut BufReader<R>,
    output: &mut DuplexStream,
) -> io::Result<()> {
    loop {
        let mut length: Option<Option<usize>> = None;
        let mut header_lines = 0;
        loop {
            let Some(line) = read_header_line(input).await? else {
                return Ok(());
            };
            let line = String::from_utf8_lossy(&line);
            if line.is_empty() {
                if header_lines > 0 {
                    break;
                }
                continue;
            }
            header_lines += 1;
            if let Some(value) = content_length(&line) {
                length = Some(value);
            }
        }
        let Some(Some(length)) = length else {
            let problem = "a message header without a valid Content-Length";
            report(output, Fault::parse(problem.to_owned())).await?;
            continue;
        };
        if length > MAX_MESSAGE_BYTES {
            // Answered at once: skipping the body may take a while.
            let problem =
                format!("a message of {length} bytes, over the limit of {MAX_MESSAGE_BYTES}");
            report(output, Fault::parse(problem)).await?;
            let skipped =
                tokio::io::copy(&mut input.take(length as u64), &mut tokio::io::sink()).await?;
            if skipped < length as u64 {
                return Ok(());
            }
            continue;
        }
        let mut body = vec![0; length];
        input.read_exact(&mut body).await?;
        match check_message(&body) {
            Ok(()) => write_frame(output, &body).await?,
            Err(fault) => report(output, fault).await?,
        }
    }
}

/// The server's standard output, which says (through `closed`) when a
/// write to it first fails: the client has gone.
pub struct Output<W> {
    inner: W,
    closed: Arc<Notify>,
}

impl<W> Output<W> {
    pub fn new(inner: W, closed: Arc<Notify>) -> Self {
        Output { inner, closed }
    }

    fn noting<T>(&self, result: Poll<io::Result<T>>) -> Poll<io::Result<T>> {
        if let Poll::Ready(Err(_)) = &result {
            self.closed.notify_one();
        }
        result
    }
}

impl<W: AsyncWrite + Unpin> AsyncWrite for Output<W> {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let result = Pin::new(&mut self.inner).poll_write(cx, buf);
        self.noting(result)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let result = Pin::new(&mut self.inner).poll_flush(cx);
        self.noting(result)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let result = Pin::new(&mut self.inner).poll_shutdown(cx);
        self.noting(result)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_length_is_found_after_the_rest_of_a_broken_body() {
        assert_eq!(content_length("Content-Length: 12"), Some(Some(12)));
        assert_eq!(content_length("content-length:7 "), Some(Some(7)));
        assert_eq!(content_length("\"x\"}Content-Length: 40"), Some(Some(40)));
        assert_eq!(content_length("Content-Length: -1"), Some(None));
        assert_eq!(content_length("Content-Type: text"), None);
    }

    #[test]
    fn messages_are_judged_as_the_library_judges_them() {
        assert!(check_message(br#"{"jsonrpc":"2.0","method":"x"}"#).is_ok());
        assert!(check_message(br#"{"jsonrpc":"2.0","id":3,"result":null}"#).is_ok());
        let not_json = check_message(b"{nope").unwrap_err();
        assert_eq!(not_json.kind, PARSE_ERROR);
        let old = check_message(br#"{"jsonrpc":"1.0","id":"a","method":"x"}"#).unwrap_err();
        assert_eq!(
            (old.kind, old.id),
            (INVALID_REQUEST, serde_json::json!("a"))
        );
        let float_id = check_message(br#"{"jsonrpc":"2.0","id":1.5,"method":"x"}"#).unwrap_err();
        assert_eq!(float_id.id, serde_json::Value::Null);
        let dollar = check_message(br#"{"jsonrpc":"2.0","id":9,"method":"$/x"}"#).unwrap_err();
        assert_eq!(
            (dollar.kind, dollar.id),
            (METHOD_NOT_FOUND, serde_json::json!(9))
        );
        assert!(check_message(br#"{"jsonrpc":"2.0","method":"$/cancelRequest"}"#).is_ok());
        let bytes = check_message(b"{\"jsonrpc\":\"2.0\",\"method\":\"\xff\"}").unwrap_err();
        assert_eq!(bytes.kind, PARSE_ERROR);
    }
}
