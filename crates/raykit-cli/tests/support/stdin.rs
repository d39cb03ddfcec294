//! Running the binary with bytes on its standard input.

use std::io::Write;
use std::process::{Command, Output, Stdio};

/// Runs `command` with `input` on its standard input; both outputs kept.
pub fn run_with_stdin(command: &mut Command, input: &[u8]) -> Output {
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("raykit starts");
    child
        .stdin
        .take()
        .expect("a piped standard input")
        .write_all(input)
        .expect("raykit reads its input");
    child.wait_with_output().expect("raykit ends")
}
