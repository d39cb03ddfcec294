//! A guard in front of the protocol library's reader. tower-lsp-server
//! stops reading at the first message it cannot decode (tokio-util's
//! framed reader ends its stream after an error), so one malformed message
//! would end the session. Here every message is framed and checked first:
//! well-formed ones pass through unchanged; anything else becomes a
//! `raykit/invalidMessage` request, which the server answers with a
//! JSON-RPC parse error, and reading goes on.

use tokio::io::{AsyncBufReadExt, AsyncRead, AsyncReadExt, AsyncWriteExt, BufReader, DuplexStream};

/// Messages larger than this are refused (and skipped) rather than read.
pub const MAX_MESSAGE_BYTES: usize = 64 << 20;

pub const INVALID_MESSAGE: &str = "raykit/invalidMessage";

/// Reads `input` and returns what the protocol library should read.
pub fn checked(input: impl AsyncRead + Unpin + Send + 'static) -> DuplexStream {
    let (reader, writer) = tokio::io::duplex(1 << 16);
    tokio::spawn(forward(BufReader::new(input), writer));
    reader
}

async fn write_frame(output: &mut DuplexStream, body: &[u8]) -> std::io::Result<()> {
    output
        .write_all(format!("Content-Length: {}\r\n\r\n", body.len()).as_bytes())
        .await?;
    output.write_all(body).await
}

async fn report(output: &mut DuplexStream, problem: &str) -> std::io::Result<()> {
    let request = serde_json::json!({
        "jsonrpc": "2.0",
        "id": "raykit-invalid-message",
        "method": INVALID_MESSAGE,
        "params": { "problem": problem },
    });
    write_frame(output, request.to_string().as_bytes()).await
}

async fn forward<R: AsyncRead + Unpin>(mut input: BufReader<R>, mut output: DuplexStream) {
    // Ends when the client closes its side or the server stops reading.
    let _ = forward_messages(&mut input, &mut output).await;
}

async fn forward_messages<R: AsyncRead + Unpin>(
    input: &mut BufReader<R>,
    output: &mut DuplexStream,
) -> std::io::Result<()> {
    loop {
        let mut length: Option<usize> = None;
        let mut header_lines = 0;
        loop {
            let mut line = Vec::new();
            if input.read_until(b'\n', &mut line).await? == 0 {
                return Ok(());
            }
            let line = String::from_utf8_lossy(&line);
            let line = line.trim_end_matches(['\r', '\n']);
            if line.is_empty() {
                if header_lines > 0 {
                    break;
                }
                continue;
            }
            header_lines += 1;
            if let Some((name, value)) = line.split_once(':') {
                if name.trim().eq_ignore_ascii_case("content-length") {
                    length = value.trim().parse().ok();
                }
            }
        }
        let Some(length) = length else {
            report(output, "a message header without a valid Content-Length").await?;
            continue;
        };
        if length > MAX_MESSAGE_BYTES {
            let skipped =
                tokio::io::copy(&mut input.take(length as u64), &mut tokio::io::sink()).await?;
            report(
                output,
                &format!("a message of {length} bytes, over the limit of {MAX_MESSAGE_BYTES}"),
            )
            .await?;
            if skipped < length as u64 {
                return Ok(());
            }
            continue;
        }
        let mut body = vec![0; length];
        input.read_exact(&mut body).await?;
        match serde_json::from_slice::<serde_json::Value>(&body) {
            Ok(_) => write_frame(output, &body).await?,
            Err(error) => report(output, &format!("a message that is not JSON: {error}")).await?,
        }
    }
}
