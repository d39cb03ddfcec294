//! The language server under Emacs eglot 1.9 (Debian's emacs-nox and
//! elpa-eglot, which .ci/run installs): diagnostics, a hover, and a clean
//! shutdown on eglot's `shutdown` with params null.

use std::path::Path;
use std::process::Command;

fn emacs() -> Option<&'static str> {
    let found = Command::new("emacs")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found && std::env::var_os("CI").is_some() {
        panic!("CI must have Emacs: apt-get install emacs-nox elpa-eglot");
    }
    found.then_some("emacs")
}

#[test]
fn eglot_gets_diagnostics_and_a_hover_and_shuts_the_server_down() {
    let Some(emacs) = emacs() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install Emacs with eglot (see .ci/run)"
        );
        eprintln!("skipped: no emacs on PATH (apt-get install emacs-nox elpa-eglot)");
        return;
    };
    let editors = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../editors");
    let output = Command::new("timeout")
        .arg("120")
        .arg(emacs)
        .arg("--batch")
        .arg("-l")
        .arg(editors.join("emacs/raykit-eglot-test.el"))
        .arg(editors.join("nvim/test/scene.ray"))
        .env("RAYKIT_BIN", env!("CARGO_BIN_EXE_raykit"))
        .output()
        .expect("emacs runs");
    let report = String::from_utf8_lossy(&output.stdout).into_owned()
        + &String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{report}");
    assert!(
        report.contains("raykit eglot: all checks passed"),
        "{report}"
    );
}
