//! Shell completions and the manual page come from the same clap
//! definitions as the commands, so they know every subcommand and flag.

use std::process::Command;

fn raykit(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .args(args)
        .output()
        .unwrap();
    assert!(output.status.success(), "{args:?}");
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn every_shell_gets_a_script_that_knows_the_commands() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let script = raykit(&["completions", shell]);
        for word in ["check", "fmt", "render", "stdin-filename", "statistics"] {
            assert!(script.contains(word), "{shell}: no {word}");
        }
    }
    // The bash script is one bash reads.
    let script = raykit(&["completions", "bash"]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("raykit.bash");
    std::fs::write(&path, script).unwrap();
    let parsed = Command::new("bash").arg("-n").arg(&path).status().unwrap();
    assert!(parsed.success());
}

#[test]
fn the_manual_page_is_roff_naming_the_commands() {
    let page = raykit(&["man"]);
    assert!(page.contains(".TH raykit 1"), "{page}");
    for command in ["check", "fmt", "render", "lsp", "completions"] {
        assert!(page.contains(command), "{command}");
    }
}
