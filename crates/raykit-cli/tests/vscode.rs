//! The VS Code extension in a real workbench: code-server with the
//! linux-x64 .vsix, which carries this build's raykit, driven by Playwright
//! in Chromium (`editors/vscode/test/workbench.mjs`): the error squiggle,
//! the hover, colour swatches and the preview panel's picture, with no
//! `raykit` on PATH and no `raykit.path`. .ci/run installs code-server and
//! names it in CODE_SERVER; the screenshot is kept as
//! target/artifacts/vscode-workbench.png.

use std::path::Path;
use std::process::Command;

#[test]
fn the_extension_works_in_a_real_workbench() {
    let Some(code_server) = std::env::var_os("CODE_SERVER") else {
        if std::env::var_os("CI").is_some() {
            panic!("CI must set CODE_SERVER (see .ci/run)");
        }
        eprintln!("skipped: CODE_SERVER is not set (see .ci/run for the setup)");
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let artifacts = root.join("target/artifacts");
    std::fs::create_dir_all(&artifacts).unwrap();
    let screenshot = artifacts.join("vscode-workbench.png");
    let extension = root.join("editors/vscode");
    let vsix = artifacts.join("raykit-linux-x64.vsix");
    let packaged = Command::new("node")
        .arg(extension.join("scripts/package.mjs"))
        .args(["--target", "linux-x64", "-o"])
        .arg(&vsix)
        .current_dir(&extension)
        .env("RAYKIT_BIN", env!("CARGO_BIN_EXE_raykit"))
        .output()
        .expect("node runs");
    assert!(packaged.status.success(), "{packaged:?}");
    // The workbench must find the server in the package: no raykit on PATH.
    let path = std::env::var_os("PATH").unwrap_or_default();
    let without_raykit = std::env::join_paths(
        std::env::split_paths(&path).filter(|dir| !dir.join("raykit").exists()),
    )
    .unwrap();
    let output = Command::new("timeout")
        .arg("300")
        .arg("node")
        .arg(extension.join("test/workbench.mjs"))
        .arg(&screenshot)
        .current_dir(&extension)
        .env("CODE_SERVER", code_server)
        .env("VSIX", &vsix)
        .env("PATH", without_raykit)
        .output()
        .expect("node runs");
    let report = String::from_utf8_lossy(&output.stdout).into_owned()
        + &String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{report}");
    assert!(
        report.contains("raykit workbench: all checks passed"),
        "{report}"
    );
    assert!(screenshot.is_file());
}
