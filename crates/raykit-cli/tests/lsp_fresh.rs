//! Every request answers for every change sent before it: an edit and a
//! request sent with no pause between them, as editors send them, get the
//! answer of the edited text, never an older analysis's nor an empty one.

#[path = "support/lsp_client.rs"]
#[allow(
    dead_code,
    reason = "shared with the benchmark, which uses other parts"
)]
mod lsp_client;

use lsp_client::{position, Server};
use serde_json::{json, Value};

const TRIALS: usize = 30;

fn uri(trial: usize) -> String {
    format!("file:///tmp/raykit-fresh/scene-{trial}.ray")
}

fn started() -> Server {
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server
}

/// Opens `text` at `uri` and, without waiting, replaces it with `edited`.
fn open_then_edit(server: &mut Server, uri: &str, text: &str, edited: &str) {
    server.open(uri, text);
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"text": edited}]}),
    );
}

fn labels(completion: &Value) -> Vec<String> {
    completion["result"]
        .as_array()
        .unwrap_or(&Vec::new())
        .iter()
        .map(|item| item["label"].as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn completion_right_after_an_edit_completes_the_edited_text() {
    let mut server = started();
    for trial in 0..TRIALS {
        let uri = uri(trial);
        open_then_edit(
            &mut server,
            &uri,
            "sphere 1 0 0 0\n",
            "sphere 1 0 0 0\nlight 1 ",
        );
        let completion = server.request(
            "textDocument/completion",
            json!({"textDocument": {"uri": uri}, "position": position(1, 8)}),
        );
        let labels = labels(&completion);
        assert!(
            labels.iter().any(|l| l == "point"),
            "trial {trial}: {labels:?}"
        );
        assert!(
            !labels.iter().any(|l| l == "sphere"),
            "trial {trial}: {labels:?}"
        );
    }
    server.stop();
}

#[test]
fn colours_hints_and_hovers_right_after_opening_are_never_empty() {
    let mut server = started();
    let text = "background .2 .4 .8\nfov 45\nscreen 640 480\nsphere 1 0 0 0\n";
    for trial in 0..TRIALS {
        let uri = uri(100 + trial);
        server.open(&uri, text);
        let document = json!({"uri": uri});
        let colors = server.request(
            "textDocument/documentColor",
            json!({"textDocument": document}),
        );
        let colors = colors["result"].as_array().cloned().unwrap_or_default();
        assert_eq!(colors.len(), 1, "trial {trial}: {colors:?}");
        let hints = server.request(
            "textDocument/inlayHint",
            json!({"textDocument": document, "range": {"start": position(0, 0), "end": position(4, 0)}}),
        );
        let hints = hints["result"].as_array().cloned().unwrap_or_default();
        assert!(!hints.is_empty(), "trial {trial}");
        // Hover on fov after an edit that changes the screen: the new vfov.
        server.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": 2},
                   "contentChanges": [{"range": {"start": position(2, 7), "end": position(2, 14)}, "text": "640 640"}]}),
        );
        let hover = server.request(
            "textDocument/hover",
            json!({"textDocument": document, "position": position(1, 1)}),
        );
        let markdown = hover["result"]["contents"]["value"]
            .as_str()
            .unwrap_or_default();
        assert!(
            markdown.contains("vertical 45.00°"),
            "trial {trial}: {markdown}"
        );
    }
    server.stop();
}

#[test]
fn a_preview_right_after_an_edit_draws_the_edited_scene() {
    use base64::Engine as _;
    let mut server = started();
    for trial in 0..10 {
        let uri = uri(200 + trial);
        open_then_edit(
            &mut server,
            &uri,
            "background 0 0 0\nsphere 1 0 0 0\n",
            "background 1 0 0\nsphere 1 0 0 0\n",
        );
        let preview = server.request(
            "workspace/executeCommand",
            json!({"command": "raykit.renderPreview", "arguments": [uri, {"width": 8, "height": 8}]}),
        );
        let png = base64::engine::general_purpose::STANDARD
            .decode(preview["result"]["png"].as_str().unwrap_or_default())
            .unwrap();
        let image = image::load_from_memory(&png).unwrap().to_rgb8();
        // The corner is background: red, the edited scene's.
        assert_eq!(image.get_pixel(0, 0).0, [255, 0, 0], "trial {trial}");
    }
    server.stop();
}
