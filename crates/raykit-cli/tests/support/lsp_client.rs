//! A minimal language-server client over the spawned `raykit lsp`: frames
//! JSON-RPC messages, waits for responses and notifications. Shared by the
//! integration tests and the latency benchmark.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

pub const PATIENCE: Duration = Duration::from_secs(20);

pub struct Server {
    pub child: Child,
    pub stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
    /// Notifications read while waiting for something else.
    pub pending: Vec<Value>,
}

fn read_message(reader: &mut impl BufRead) -> Option<Value> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(value) = line.strip_prefix("Content-Length: ") {
            length = value.parse().ok();
        }
    }
    let mut body = vec![0; length?];
    reader.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

impl Server {
    pub fn start() -> Server {
        Self::start_with(&[])
    }

    pub fn start_with(env: &[(&str, &str)]) -> Server {
        Self::spawn(Command::new(env!("CARGO_BIN_EXE_raykit")).envs(env.iter().copied()))
    }

    /// A server whose working directory is `dir`, so that anything it
    /// resolved against its own directory would land there.
    pub fn start_in(dir: &Path) -> Server {
        Self::spawn(Command::new(env!("CARGO_BIN_EXE_raykit")).current_dir(dir))
    }

    fn spawn(command: &mut Command) -> Server {
        let mut child = command
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("raykit lsp starts");
        let stdin = child.stdin.take().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let (sender, messages) = channel();
        std::thread::spawn(move || {
            while let Some(message) = read_message(&mut stdout) {
                if sender.send(message).is_err() {
                    break;
                }
            }
        });
        Server {
            child,
            stdin,
            messages,
            next_id: 1,
            pending: Vec::new(),
        }
    }

    pub fn send(&mut self, message: Value) {
        self.send_raw(&message.to_string());
    }

    pub fn send_raw(&mut self, body: &str) {
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    pub fn next(&mut self, deadline: Instant) -> Value {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.messages.recv_timeout(left) {
            Ok(message) => message,
            Err(RecvTimeoutError::Timeout) => panic!("no message from the server in time"),
            Err(RecvTimeoutError::Disconnected) => panic!("the server closed its output"),
        }
    }

    /// The next message, or `None` when none comes within `wait`.
    pub fn next_within(&mut self, wait: Duration) -> Option<Value> {
        self.messages.recv_timeout(wait).ok()
    }

    /// Closes the server's standard input, as a client that goes away
    /// does, and leaves the process to be waited for.
    pub fn close_input(self) -> Child {
        drop(self.stdin);
        self.child
    }

    pub fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        let deadline = Instant::now() + PATIENCE;
        loop {
            let message = self.next(deadline);
            if message["id"] == json!(id) && message.get("method").is_none() {
                return message;
            }
            self.pending.push(message);
        }
    }

    /// The response to request `id` (sent by hand with [`Server::send`]),
    /// whether it came already or is still to come.
    pub fn response(&mut self, id: &Value) -> Value {
        self.take(|message| message["id"] == *id && message.get("method").is_none())
    }

    /// The next request the server sends the client with `method`.
    pub fn request_from_server(&mut self, method: &str) -> Value {
        self.take(|message| message["method"] == method && message.get("id").is_some())
    }

    /// The first message, pending or still to come, that `is_it`.
    fn take(&mut self, is_it: impl Fn(&Value) -> bool) -> Value {
        if let Some(i) = self.pending.iter().position(&is_it) {
            return self.pending.remove(i);
        }
        let deadline = Instant::now() + PATIENCE;
        loop {
            let message = self.next(deadline);
            if is_it(&message) {
                return message;
            }
            self.pending.push(message);
        }
    }

    pub fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// The next `publishDiagnostics` for `uri` whose version is `version`.
    pub fn diagnostics(&mut self, uri: &str, version: i64) -> Vec<Value> {
        let wanted = |message: &Value| {
            message["method"] == "textDocument/publishDiagnostics"
                && message["params"]["uri"] == uri
                && message["params"]["version"] == json!(version)
        };
        if let Some(i) = self.pending.iter().position(wanted) {
            let message = self.pending.remove(i);
            return message["params"]["diagnostics"].as_array().unwrap().clone();
        }
        let deadline = Instant::now() + PATIENCE;
        loop {
            let message = self.next(deadline);
            if wanted(&message) {
                return message["params"]["diagnostics"].as_array().unwrap().clone();
            }
            self.pending.push(message);
        }
    }

    pub fn initialize(&mut self, encodings: &[&str]) -> Value {
        self.initialize_with(
            json!({"processId": null, "rootUri": null, "capabilities": {"general": {"positionEncodings": encodings}}}),
        )
    }

    /// `initialize` with the given parameters, then `initialized`.
    pub fn initialize_with(&mut self, params: Value) -> Value {
        let response = self.request("initialize", params);
        self.notify("initialized", json!({}));
        response
    }

    /// A server with `text` open at `uri`, analysed once.
    pub fn opened(uri: &str, text: &str) -> Server {
        let mut server = Server::start();
        server.initialize(&["utf-16"]);
        server.open(uri, text);
        server.diagnostics(uri, 1);
        server
    }

    pub fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "rayshade", "version": 1, "text": text}}),
        );
    }

    pub fn stop(mut self) {
        let response = self.request("shutdown", json!(null));
        assert!(response.get("error").is_none(), "{response}");
        self.notify("exit", json!(null));
        // The client keeps standard input open: the server must exit anyway.
        let deadline = Instant::now() + PATIENCE;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                assert!(status.success(), "{status}");
                return;
            }
            assert!(
                Instant::now() < deadline,
                "the server did not exit after `exit`"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

pub fn position(line: u32, character: u32) -> Value {
    json!({"line": line, "character": character})
}

/// How `child` ended, if it did within `within`; a process still running
/// then is killed, so that a failing test leaves none behind.
pub fn exit_within(child: &mut Child, within: Duration) -> Option<ExitStatus> {
    let deadline = Instant::now() + within;
    while Instant::now() < deadline {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// The resident memory of process `pid` in KiB (`VmRSS`, or `VmHWM` for
/// its peak), from /proc; `None` where there is no /proc.
pub fn memory_kib(pid: u32, field: &str) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|line| line.strip_prefix(field)?.strip_prefix(':'))
        .and_then(|kb| kb.trim().trim_end_matches("kB").trim().parse().ok())
}
