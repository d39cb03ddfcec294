//! The language server under abuse, over the spawned binary's standard
//! input and output: broken framing and bodies, huge messages, requests
//! out of order, positions and edits that make no sense, floods of edits
//! and cancellations, clients that vanish, and scenes that reach outside
//! the workspace. After each abuse that leaves the connection up, a hover
//! proves the server still answers correctly.

#[path = "support/lsp_client.rs"]
#[allow(
    dead_code,
    reason = "shared with the other tests and the benchmarks, which use other parts"
)]
mod lsp_client;
#[path = "support/soak.rs"]
#[allow(
    dead_code,
    reason = "shared with the soak benchmark, which reports more of it"
)]
mod soak;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use lsp_client::{exit_within, position, Server, PATIENCE};
use serde_json::{json, Value};

const URI: &str = "file:///tmp/raykit-lsp-abuse/scene.ray";
const SCENE: &str = "surface red diffuse 1 0 0\nsphere red 1 0 0 0\n";

/// How long a server may take to exit once its client has gone.
const EXIT_WITHIN: Duration = Duration::from_secs(10);

/// The hover on `sphere` in [`SCENE`] (line 1) explains the keyword: the
/// server is alive and answers from the right text.
fn assert_hover_works(server: &mut Server, uri: &str, line: u32) {
    let hover = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": uri}, "position": position(line, 2)}),
    );
    let text = hover["result"]["contents"]["value"].as_str().unwrap_or("");
    assert!(text.contains("sphere"), "{hover}");
}

/// The next message that is an error response with `code`.
fn error_response(server: &mut Server, code: i64) -> Value {
    let deadline = Instant::now() + PATIENCE;
    loop {
        let message = server.next(deadline);
        if message["error"]["code"] == code && message.get("method").is_none() {
            return message;
        }
        server.pending.push(message);
    }
}

fn send_framed(server: &mut Server, body: &[u8]) {
    write!(server.stdin, "Content-Length: {}\r\n\r\n", body.len()).unwrap();
    server.stdin.write_all(body).unwrap();
    server.stdin.flush().unwrap();
}

fn opened() -> Server {
    Server::opened(URI, SCENE)
}

#[test]
fn malformed_headers_and_bodies_are_answered_with_errors() {
    let mut server = opened();
    let header_faults: [&[u8]; 4] = [
        b"Content-Length: many\r\n\r\n",
        b"Content-Length: -4\r\n\r\n",
        b"X-Nothing: at all\r\n\r\n",
        b"Content-Length: 0\r\n\r\n",
    ];
    for fault in header_faults {
        server.stdin.write_all(fault).unwrap();
        server.stdin.flush().unwrap();
        let error = error_response(&mut server, -32700);
        assert_eq!(error["id"], Value::Null, "{error}");
    }
    // A header line of a megabyte and no length: refused, and not kept.
    let long_line = format!("X-Padding: {}\r\n\r\n", "x".repeat(1 << 20));
    server.stdin.write_all(long_line.as_bytes()).unwrap();
    error_response(&mut server, -32700);

    send_framed(&mut server, b"{\"jsonrpc\": \"2.0\", \"id\": ");
    let not_json = error_response(&mut server, -32700);
    assert!(not_json["error"]["message"]
        .as_str()
        .unwrap()
        .contains("not JSON"));
    send_framed(
        &mut server,
        b"{\"jsonrpc\":\"2.0\",\"method\":\"\xff\xfe\"}",
    );
    let not_utf8 = error_response(&mut server, -32700);
    assert!(not_utf8["error"]["message"]
        .as_str()
        .unwrap()
        .contains("UTF-8"));

    // JSON, but not JSON-RPC: invalid requests, with the message's id when
    // it has one, so that a client waiting on it is answered.
    for (body, id) in [
        (json!({}), Value::Null),
        (json!([1, 2, 3]), Value::Null),
        (json!(42), Value::Null),
        (
            json!({"jsonrpc": "1.0", "id": 41, "method": "textDocument/hover"}),
            json!(41),
        ),
        (
            json!({"id": "forty-two", "method": "shutdown"}),
            json!("forty-two"),
        ),
        (
            json!({"jsonrpc": "2.0", "id": 1.5, "method": "shutdown"}),
            Value::Null,
        ),
        (json!({"jsonrpc": "2.0", "id": 43, "method": 7}), json!(43)),
    ] {
        send_framed(&mut server, body.to_string().as_bytes());
        let error = error_response(&mut server, -32600);
        assert_eq!(error["id"], id, "{body}: {error}");
    }
    // A stray response to a request the server never sent is ignored.
    server.send(json!({"jsonrpc": "2.0", "id": 999, "result": null}));
    assert_hover_works(&mut server, URI, 1);
    server.stop();
}

#[test]
fn a_wrong_content_length_costs_only_the_messages_it_runs_into() {
    let mut server = opened();
    let hover = |id: i64| {
        json!({"jsonrpc": "2.0", "id": id, "method": "textDocument/hover",
               "params": {"textDocument": {"uri": URI}, "position": position(1, 2)}})
        .to_string()
    };
    // Too short: the body is cut, the rest runs into the next header.
    let body = hover(500);
    write!(
        server.stdin,
        "Content-Length: {}\r\n\r\n{body}",
        body.len() - 10
    )
    .unwrap();
    server.send_raw(&hover(501));
    server.send_raw(&hover(502));
    error_response(&mut server, -32700);
    // Too long: the body swallows the start of the next message.
    let body = hover(600);
    write!(
        server.stdin,
        "Content-Length: {}\r\n\r\n{body}",
        body.len() + 20
    )
    .unwrap();
    server.send_raw(&hover(601));
    server.send_raw(&hover(602));
    server.send_raw(&hover(603));
    error_response(&mut server, -32700);
    // Reading found its feet again: the last of each run is answered.
    for id in [502, 603] {
        let answer = server.response(&json!(id));
        assert!(
            answer["result"]["contents"]["value"]
                .as_str()
                .unwrap()
                .contains("sphere"),
            "{answer}"
        );
    }
    assert_hover_works(&mut server, URI, 1);
    server.stop();
}

#[test]
fn huge_messages_are_refused_or_served() {
    let mut server = opened();
    // Over the 64 MiB limit: refused at once, its bytes skipped.
    let limit = 64 << 20;
    let length = limit + 1;
    write!(server.stdin, "Content-Length: {length}\r\n\r\n").unwrap();
    let refused = error_response(&mut server, -32700);
    assert!(
        refused["error"]["message"]
            .as_str()
            .unwrap()
            .contains("over the limit"),
        "{refused}"
    );
    let chunk = vec![b' '; 1 << 20];
    let mut left = length;
    while left > 0 {
        let n = left.min(chunk.len());
        server.stdin.write_all(&chunk[..n]).unwrap();
        left -= n;
    }
    assert_hover_works(&mut server, URI, 1);

    // Under the limit, a request with 8 MB of padding is simply served.
    let padding = "p".repeat(8 << 20);
    let hover = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(1, 2), "padding": padding}),
    );
    assert!(
        hover["result"]["contents"]["value"].is_string(),
        "no answer"
    );
    // And a document of 8 MB of comment is opened and analysed.
    let big_uri = "file:///tmp/raykit-lsp-abuse/big.ray";
    let big = format!("/* {} */\n{SCENE}", "c".repeat(8 << 20));
    server.open(big_uri, &big);
    server.diagnostics(big_uri, 1);
    assert_hover_works(&mut server, big_uri, 2);
    server.stop();
}

#[test]
fn requests_out_of_order_are_refused() {
    let mut server = Server::start();
    let early = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(1, 2)}),
    );
    assert_eq!(early["error"]["code"], -32002, "{early}");
    let early_shutdown = server.request("shutdown", json!(null));
    assert_eq!(early_shutdown["error"]["code"], -32002, "{early_shutdown}");
    // A notification before initialize is dropped, not kept for later.
    server.open(URI, SCENE);
    let init = server.initialize(&["utf-16"]);
    assert!(init["result"]["capabilities"].is_object(), "{init}");
    let again = server.request("initialize", json!({"capabilities": {}}));
    assert_eq!(again["error"]["code"], -32600, "{again}");
    let unopened = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(1, 2)}),
    );
    assert_eq!(unopened["result"], Value::Null, "{unopened}");
    server.open(URI, SCENE);
    server.diagnostics(URI, 1);
    assert_hover_works(&mut server, URI, 1);

    // After shutdown, requests are invalid; exit then ends with status 0.
    let down = server.request("shutdown", json!(null));
    assert!(down.get("error").is_none(), "{down}");
    let late = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(1, 2)}),
    );
    assert_eq!(late["error"]["code"], -32600, "{late}");
    server.notify("exit", json!(null));
    let status = exit_within(&mut server.child, EXIT_WITHIN).expect("exits after `exit`");
    assert_eq!(status.code(), Some(0));
}

#[test]
fn exit_without_shutdown_ends_with_status_1() {
    let mut server = opened();
    server.notify("exit", json!(null));
    let status = exit_within(&mut server.child, EXIT_WITHIN).expect("exits after `exit`");
    assert_eq!(
        status.code(),
        Some(1),
        "the protocol's status for no shutdown"
    );
}

#[test]
fn unknown_methods_and_bad_parameters_are_errors() {
    let mut server = opened();
    for method in ["raykit/noSuch", "$/noSuch", "textDocument/noSuch", ""] {
        let answer = server.request(method, json!({}));
        assert_eq!(answer["error"]["code"], -32601, "{method}: {answer}");
    }
    // Unknown notifications are ignored, `$/` ones as the protocol says.
    server.notify("$/noSuch", json!({"x": 1}));
    server.notify("raykit/noSuch", json!(null));
    for params in [
        json!(null),
        json!({"textDocument": {"uri": URI}}),
        json!({"textDocument": {"uri": URI}, "position": "here"}),
        json!({"textDocument": {"uri": URI}, "position": {"line": -1, "character": 0}}),
        json!({"textDocument": {"uri": 5}, "position": position(0, 0)}),
    ] {
        let answer = server.request("textDocument/hover", params.clone());
        assert_eq!(answer["error"]["code"], -32602, "{params}: {answer}");
    }
    for arguments in [
        json!([]),
        json!([7]),
        json!(["not a uri"]),
        json!(["file:///not/open.ray"]),
    ] {
        let answer = server.request(
            "workspace/executeCommand",
            json!({"command": "raykit.renderPreview", "arguments": arguments}),
        );
        assert_eq!(answer["error"]["code"], -32602, "{arguments}: {answer}");
    }
    let unknown_command = server.request(
        "workspace/executeCommand",
        json!({"command": "raykit.noSuch", "arguments": []}),
    );
    assert_eq!(unknown_command["error"]["code"], -32602);
    let no_rule = server.request("raykit/ruleExplanation", json!({"name": 3}));
    assert_eq!(no_rule["error"]["code"], -32602, "{no_rule}");
    // Notifications with parameters of the wrong shape are dropped.
    server.notify("textDocument/didChange", json!({"textDocument": 1}));
    server.notify("textDocument/didOpen", json!([]));
    server.notify("workspace/didChangeConfiguration", json!({"settings": 5}));
    assert_hover_works(&mut server, URI, 1);
    server.stop();
}

/// A text with a character outside the Basic Multilingual Plane (two
/// UTF-16 units, four UTF-8 bytes) for positions inside a character.
const WIDE: &str = "/* 😀 */ surface red diffuse 1 0 0\nsphere red 1 0 0 0\n";

#[test]
fn positions_out_of_range_or_inside_a_character_are_answered() {
    for encoding in ["utf-16", "utf-8"] {
        let mut server = Server::start();
        server.initialize(&[encoding]);
        server.open(URI, WIDE);
        server.diagnostics(URI, 1);
        let document = json!({"uri": URI});
        let far = position(u32::MAX, u32::MAX);
        let inside = position(0, 4);
        for at in [
            far.clone(),
            inside.clone(),
            position(1, 4000),
            position(7, 0),
        ] {
            let range = json!({"start": at, "end": far});
            let reversed = json!({"start": far, "end": position(0, 0)});
            let requests = [
                (
                    "textDocument/hover",
                    json!({"textDocument": document, "position": at}),
                ),
                (
                    "textDocument/definition",
                    json!({"textDocument": document, "position": at}),
                ),
                (
                    "textDocument/references",
                    json!({"textDocument": document, "position": at, "context": {"includeDeclaration": true}}),
                ),
                (
                    "textDocument/documentHighlight",
                    json!({"textDocument": document, "position": at}),
                ),
                (
                    "textDocument/completion",
                    json!({"textDocument": document, "position": at}),
                ),
                (
                    "textDocument/signatureHelp",
                    json!({"textDocument": document, "position": at}),
                ),
                (
                    "textDocument/prepareRename",
                    json!({"textDocument": document, "position": at}),
                ),
                (
                    "textDocument/rename",
                    json!({"textDocument": document, "position": at, "newName": "blue"}),
                ),
                (
                    "textDocument/selectionRange",
                    json!({"textDocument": document, "positions": [at, far, inside]}),
                ),
                (
                    "textDocument/inlayHint",
                    json!({"textDocument": document, "range": range}),
                ),
                (
                    "textDocument/inlayHint",
                    json!({"textDocument": document, "range": reversed}),
                ),
                (
                    "textDocument/codeAction",
                    json!({"textDocument": document, "range": reversed, "context": {"diagnostics": []}}),
                ),
                (
                    "textDocument/rangeFormatting",
                    json!({"textDocument": document, "range": reversed, "options": {"tabSize": 4, "insertSpaces": true}}),
                ),
                (
                    "textDocument/colorPresentation",
                    json!({"textDocument": document, "range": range, "color": {"red": 9.0, "green": -1.0, "blue": 0.5, "alpha": 1.0}}),
                ),
            ];
            for (method, params) in requests {
                let answer = server.request(method, params);
                let code = &answer["error"]["code"];
                // Refusing to rename where there is no name is an answer
                // too; an internal error is not.
                assert!(
                    code.is_null() || *code == -32602,
                    "{encoding} {method} at {at}: {answer}"
                );
            }
        }
        assert_hover_works(&mut server, URI, 1);
        server.stop();
    }
}

fn change(uri: &str, version: i64, range: Option<Value>, text: &str) -> Value {
    let mut change = json!({"text": text});
    if let Some(range) = range {
        change["range"] = range;
    }
    json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [change]})
}

/// The diagnostics published for `version` of `uri` with `errors` errors,
/// skipping earlier publications of the same version.
fn diagnostics_with_errors(
    server: &mut Server,
    uri: &str,
    version: i64,
    errors: usize,
) -> Vec<Value> {
    let deadline = Instant::now() + PATIENCE;
    loop {
        let diagnostics = server.diagnostics(uri, version);
        let found = diagnostics.iter().filter(|d| d["severity"] == 1).count();
        if found == errors {
            return diagnostics;
        }
        assert!(
            Instant::now() < deadline,
            "never {errors} errors: {diagnostics:?}"
        );
    }
}

#[test]
fn edits_with_wrong_versions_or_ranges_keep_the_text_whole() {
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(URI, WIDE);
    server.diagnostics(URI, 1);
    let edits = [
        // Past the end: appended.
        json!({"start": position(90, 0), "end": position(99, 9)}),
        // Reversed: taken in order (`/*` replaced by itself).
        json!({"start": position(0, 2), "end": position(0, 0)}),
        // Inside the emoji (its second UTF-16 unit) and past a line's end.
        json!({"start": position(0, 4), "end": position(0, 4)}),
        json!({"start": position(1, 500), "end": position(1, 900)}),
    ];
    let texts = ["sphere 1 0 0 0\n", "/*", " ", " sphere 1 2 3"];
    // Versions going down, and repeating.
    for (version, (range, text)) in [1, 0, -5, -5].into_iter().zip(edits.into_iter().zip(texts)) {
        server.notify(
            "textDocument/didChange",
            change(URI, version, Some(range), text),
        );
    }
    // Only the short sphere, at the end of line 1, is wrong: the emoji
    // stayed whole and everything else landed where it should.
    let wrong = diagnostics_with_errors(&mut server, URI, -5, 1);
    let error = wrong.iter().find(|d| d["severity"] == 1).unwrap();
    assert_eq!(error["range"]["start"], position(1, 19), "{wrong:?}");
    // The same version twice in a row, the second text broken: the newest
    // text is analysed even though the version did not move.
    server.notify("textDocument/didChange", change(URI, 3, None, SCENE));
    server.notify(
        "textDocument/didChange",
        change(URI, 3, None, &format!("{SCENE}sphere 1 2 3\n")),
    );
    let broken = diagnostics_with_errors(&mut server, URI, 3, 1);
    let error = broken.iter().find(|d| d["severity"] == 1).unwrap();
    assert_eq!(error["range"]["start"], position(2, 0), "{broken:?}");
    // Edits to a document never opened are ignored.
    server.notify(
        "textDocument/didChange",
        change("file:///tmp/never.ray", 9, None, "x"),
    );
    server.notify(
        "textDocument/didClose",
        json!({"textDocument": {"uri": "file:///tmp/never.ray"}}),
    );
    // Opened again while open: the new text replaces the old.
    server.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "rayshade", "version": 4, "text": SCENE}}),
    );
    diagnostics_with_errors(&mut server, URI, 4, 0);
    assert_hover_works(&mut server, URI, 1);
    server.stop();
}

#[test]
fn a_thousand_edits_a_second_end_in_the_newest_text() {
    let scene = raykit_scenegen::spheres(500);
    let lines = scene.lines().count() as u32;
    let mut server = Server::opened(URI, &scene);
    let edited = lines - 3;
    // The last digit of the radius `0.4` (a tab counts one unit).
    let column = scene
        .lines()
        .nth(edited as usize)
        .unwrap()
        .find("0.4")
        .unwrap() as u32
        + 2;
    let start = Instant::now();
    let edits = 1000;
    for version in 2..2 + edits {
        let digit = format!("{}", 1 + version % 9);
        let range = json!({"start": position(edited, column), "end": position(edited, column + 1)});
        server.notify(
            "textDocument/didChange",
            change(URI, version, Some(range), &digit),
        );
        // Paced at a thousand a second.
        let due = start + Duration::from_millis((version - 1) as u64);
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
    }
    let last = 1 + edits;
    server.diagnostics(URI, last);
    // Every publication for the scene is of a newer version than the one
    // before: a stale analysis never overwrites a newer one.
    let versions: Vec<i64> = server
        .pending
        .iter()
        .filter(|m| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == URI)
        .filter_map(|m| m["params"]["version"].as_i64())
        .chain([last])
        .collect();
    assert!(versions.windows(2).all(|w| w[0] < w[1]), "{versions:?}");
    let hover = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(edited, column)}),
    );
    assert!(hover.get("error").is_none(), "{hover}");
    let tokens = server.request(
        "textDocument/semanticTokens/full",
        json!({"textDocument": {"uri": URI}}),
    );
    assert!(tokens["result"]["data"].is_array(), "{tokens}");
    server.stop();
}

#[test]
fn settings_changed_while_an_analysis_runs_are_applied() {
    // Large enough that the analysis of the edit is still running when the
    // settings arrive; the sphere short of a number is an error unless
    // `WHOLE` is defined.
    let scene = raykit_scenegen::spheres(20_000) + "#ifndef WHOLE\nsphere 1 0 0\n#endif\n";
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(URI, &scene);
    diagnostics_with_errors(&mut server, URI, 1, 1);
    server.notify("textDocument/didChange", change(URI, 2, None, &scene));
    server.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"raykit": {"defines": ["WHOLE"]}}}),
    );
    diagnostics_with_errors(&mut server, URI, 2, 0);
    server.stop();
}

#[test]
fn cancellation_storms_are_harmless() {
    let mut server = opened();
    let cancel =
        |id: Value| json!({"jsonrpc": "2.0", "method": "$/cancelRequest", "params": {"id": id}});
    // Cancellations of requests that do not exist, of every shape.
    for i in 0..500 {
        server.send(cancel(json!(100_000 + i)));
        server.send(cancel(json!(format!("no-{i}"))));
    }
    for params in [
        json!(null),
        json!({}),
        json!({"id": null}),
        json!({"id": {"deep": [1]}}),
        json!({"id": 1.5}),
    ] {
        server.send(json!({"jsonrpc": "2.0", "method": "$/cancelRequest", "params": params}));
    }
    assert_hover_works(&mut server, URI, 1);

    // A cancellation after every request: each is answered exactly once,
    // with its result or as cancelled.
    let ids: Vec<i64> = (70_000..70_200).collect();
    for &id in &ids {
        server.send(
            json!({"jsonrpc": "2.0", "id": id, "method": "textDocument/semanticTokens/full",
                           "params": {"textDocument": {"uri": URI}}}),
        );
        server.send(cancel(json!(id)));
        server.send(cancel(json!(id)));
    }
    let mut answered = std::collections::HashMap::new();
    let deadline = Instant::now() + PATIENCE;
    while answered.len() < ids.len() {
        let message = server.next(deadline);
        if let Some(id) = message["id"].as_i64().filter(|id| ids.contains(id)) {
            let cancelled = message["error"]["code"] == -32800;
            assert!(cancelled || message["result"].is_object(), "{message}");
            assert!(
                answered.insert(id, cancelled).is_none(),
                "{id} answered twice"
            );
        } else {
            server.pending.push(message);
        }
    }

    // A large preview, cancelled: answered as cancelled at once, and the
    // render stops rather than running on.
    let id = 80_000;
    server.send(json!({"jsonrpc": "2.0", "id": id, "method": "workspace/executeCommand",
                       "params": {"command": "raykit.renderPreview", "arguments": [URI, {"width": 4096, "height": 4096}]}}));
    std::thread::sleep(Duration::from_millis(100));
    server.send(cancel(json!(id)));
    let cancelled = server.response(&json!(id));
    assert_eq!(cancelled["error"]["code"], -32800, "{cancelled}");
    // One preview at a time: a preview of another document cancels it.
    let other = "file:///tmp/raykit-lsp-abuse/other.ray";
    server.open(other, SCENE);
    server.diagnostics(other, 1);
    let big = |uri: &str| json!({"command": "raykit.renderPreview", "arguments": [uri, {"width": 4096, "height": 4096}]});
    server.send(json!({"jsonrpc": "2.0", "id": id + 1, "method": "workspace/executeCommand", "params": big(URI)}));
    std::thread::sleep(Duration::from_millis(100));
    server.send(json!({"jsonrpc": "2.0", "id": id + 2, "method": "workspace/executeCommand", "params": big(other)}));
    let first = server.response(&json!(id + 1));
    assert_eq!(first["error"]["code"], -32800, "{first}");
    server.send(cancel(json!(id + 2)));
    server.response(&json!(id + 2));
    let small = server.request(
        "workspace/executeCommand",
        json!({"command": "raykit.renderPreview", "arguments": [URI, {"width": 16}]}),
    );
    assert!(small["result"]["png"].is_string(), "{small}");
    assert_hover_works(&mut server, URI, 1);
    server.stop();
}

#[test]
fn a_client_that_closes_the_input_mid_message_ends_the_server() {
    let cuts: [&[u8]; 3] = [
        b"Content-Length: 120\r\n\r\n{\"jsonrpc\": \"2.0\", \"id\": 7,",
        b"Content-Len",
        b"",
    ];
    for cut in cuts {
        let mut server = opened();
        server.stdin.write_all(cut).unwrap();
        server.stdin.flush().unwrap();
        let mut child = server.close_input();
        let status = exit_within(&mut child, EXIT_WITHIN).expect("the server exits");
        assert_eq!(status.code(), Some(1), "no shutdown came: {cut:?}");
    }
    // After shutdown, a closed input is a clean end.
    let mut server = opened();
    let down = server.request("shutdown", json!(null));
    assert!(down.get("error").is_none(), "{down}");
    let mut child = server.close_input();
    let status = exit_within(&mut child, EXIT_WITHIN).expect("the server exits");
    assert_eq!(status.code(), Some(0));
}

#[test]
fn a_client_that_closes_the_output_ends_the_server() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_raykit"))
        .arg("lsp")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    drop(child.stdout.take());
    let frame = |message: Value| {
        let body = message.to_string();
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    };
    let init =
        json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}});
    let _ = stdin.write_all(frame(init).as_bytes());
    // Keep the input open and keep asking: every answer fails to arrive.
    let deadline = Instant::now() + EXIT_WITHIN;
    let mut id = 2;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if Instant::now() > deadline {
            break None;
        }
        let hover = json!({"jsonrpc": "2.0", "id": id, "method": "textDocument/hover",
                           "params": {"textDocument": {"uri": URI}, "position": position(0, 0)}});
        // The server may be gone already, so the write may fail.
        let _ = stdin.write_all(frame(hover).as_bytes());
        id += 1;
        std::thread::sleep(Duration::from_millis(50));
    };
    let status = status.or_else(|| exit_within(&mut child, Duration::ZERO));
    let status = status.expect("the server exits once it cannot answer");
    assert_eq!(status.code(), Some(1));
}

/// A workspace with a scene, an include, a heightfield and a raykit.toml,
/// beside a folder outside it with files of the same kinds.
struct Workspace {
    root: tempfile::TempDir,
}

impl Workspace {
    fn new() -> Workspace {
        let root = tempfile::tempdir().unwrap();
        let inside = root.path().join("ws");
        let outside = root.path().join("outside");
        std::fs::create_dir_all(inside.join("lib")).unwrap();
        std::fs::create_dir_all(&outside).unwrap();
        let terrain = std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/render/terrain.hf"),
        )
        .unwrap();
        std::fs::write(inside.join("terrain.hf"), &terrain).unwrap();
        std::fs::write(outside.join("terrain.hf"), &terrain).unwrap();
        std::fs::write(inside.join("lib/part.ray"), "surface gold diffuse 1 .8 0\n").unwrap();
        std::fs::write(outside.join("secret.ray"), "surface secret diffuse 0 0 1\n").unwrap();
        std::fs::write(
            inside.join("raykit.toml"),
            "[preprocessor]\ninclude-dirs = [\"lib\"]\n",
        )
        .unwrap();
        std::os::unix::fs::symlink(outside.join("secret.ray"), inside.join("link.ray")).unwrap();
        Workspace { root }
    }

    fn inside(&self) -> PathBuf {
        self.root.path().join("ws")
    }

    fn outside(&self) -> PathBuf {
        self.root.path().join("outside")
    }

    fn uri(&self, name: &str) -> String {
        format!("file://{}", self.inside().join(name).display())
    }

    /// A server that has the workspace folder open.
    fn server(&self) -> Server {
        let mut server = Server::start_in(&self.inside());
        let folder = format!("file://{}", self.inside().display());
        server.initialize_with(json!({
            "processId": null,
            "rootUri": folder,
            "workspaceFolders": [{"uri": folder, "name": "ws"}],
            "capabilities": {},
        }));
        server
    }
}

/// Sends the `raykit` settings and returns the diagnostics of `uri`
/// analysed again under them.
fn configure(server: &mut Server, uri: &str, settings: Value) -> Vec<Value> {
    server.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"raykit": settings}}),
    );
    server.diagnostics(uri, 1)
}

/// The error diagnostics whose message mentions `text`.
fn errors_mentioning<'a>(diagnostics: &'a [Value], text: &str) -> Vec<&'a Value> {
    diagnostics
        .iter()
        .filter(|d| d["severity"] == 1 && d["message"].as_str().unwrap_or("").contains(text))
        .collect()
}

#[test]
fn includes_outside_the_workspace_are_refused_until_allowed() {
    let workspace = Workspace::new();
    let outside = workspace.outside();
    let text = format!(
        "#include <part.ray>\n#include \"../outside/secret.ray\"\n#include \"link.ray\"\n#include \"{}\"\nsphere gold 1 0 0 0\n",
        outside.join("secret.ray").display()
    );
    let uri = workspace.uri("scene.ray");
    let mut server = workspace.server();
    server.open(&uri, &text);
    let refused = server.diagnostics(&uri, 1);
    let outside_errors = errors_mentioning(&refused, "outside the workspace");
    let lines: Vec<u64> = outside_errors
        .iter()
        .map(|d| d["range"]["start"]["line"].as_u64().unwrap())
        .collect();
    assert_eq!(
        lines,
        [1, 2, 3],
        "each include that leaves the workspace: {refused:?}"
    );
    let message = outside_errors[0]["message"].as_str().unwrap();
    assert!(message.contains("raykit.includeDirs"), "{message}");
    assert!(
        message.contains("raykit.allowReadsOutsideWorkspace"),
        "{message}"
    );
    assert!(
        outside_errors[1]["message"]
            .as_str()
            .unwrap()
            .contains("resolves to"),
        "the link is named: {outside_errors:?}"
    );
    // The include inside (through raykit.toml's include-dirs) is read.
    assert!(
        errors_mentioning(&refused, "gold").is_empty(),
        "{refused:?}"
    );

    // An include directory of the editor's settings is allowed, as is
    // everything when the user says so.
    for allowing in [
        json!({"includeDirs": [outside.display().to_string()]}),
        json!({"includeDirs": [], "allowReadsOutsideWorkspace": true}),
    ] {
        let allowed = configure(&mut server, &uri, allowing);
        assert!(
            errors_mentioning(&allowed, "outside the workspace").is_empty(),
            "{allowed:?}"
        );
    }
    let confined = configure(
        &mut server,
        &uri,
        json!({"allowReadsOutsideWorkspace": false}),
    );
    assert_eq!(
        errors_mentioning(&confined, "outside the workspace").len(),
        3
    );
    // A workspace folder the client adds is inside, and one it removes is
    // no longer.
    let folders =
        |folder: &Path| json!([{"uri": format!("file://{}", folder.display()), "name": "other"}]);
    for (added, removed, refusals) in [
        (folders(&outside), json!([]), 0),
        (json!([]), folders(&outside), 3),
    ] {
        server.notify(
            "workspace/didChangeWorkspaceFolders",
            json!({"event": {"added": added, "removed": removed}}),
        );
        let diagnostics = server.diagnostics(&uri, 1);
        assert_eq!(
            errors_mentioning(&diagnostics, "outside the workspace").len(),
            refusals,
            "{diagnostics:?}"
        );
    }
    server.stop();
}

#[test]
fn a_preview_does_not_read_data_files_outside_the_workspace() {
    let workspace = Workspace::new();
    let uri = workspace.uri("scene.ray");
    std::os::unix::fs::symlink(
        workspace.outside().join("terrain.hf"),
        workspace.inside().join("linked.hf"),
    )
    .unwrap();
    let mut server = workspace.server();
    let scene = |hf: &str| {
        format!("eyep 0 -8 4\nlookp 0 0 0\nlight 1 point 0 -5 5\nheightfield {hf} scale 4 4 1 translate -2 -2 0\n")
    };
    let preview = |server: &mut Server| {
        server.request(
            "workspace/executeCommand",
            json!({"command": "raykit.renderPreview", "arguments": [uri, {"width": 16}]}),
        )
    };
    server.open(&uri, &scene("terrain.hf"));
    server.diagnostics(&uri, 1);
    let inside = preview(&mut server);
    assert!(inside["result"]["png"].is_string(), "{inside}");
    for (version, path) in [
        (2, "../outside/terrain.hf".to_owned()),
        (3, "linked.hf".to_owned()),
    ] {
        server.notify(
            "textDocument/didChange",
            change(&uri, version, None, &scene(&path)),
        );
        server.diagnostics(&uri, version);
        let refused = preview(&mut server);
        assert!(refused["result"]["png"].is_null(), "{refused}");
        let error = refused["result"]["errors"][0].as_str().unwrap();
        assert!(
            error.contains("is not read") && error.contains("allowReadsOutsideWorkspace"),
            "{error}"
        );
    }
    server.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"raykit": {"allowReadsOutsideWorkspace": true}}}),
    );
    server.diagnostics(&uri, 3);
    let allowed = preview(&mut server);
    assert!(allowed["result"]["png"].is_string(), "{allowed}");
    server.stop();
}

/// Every file under `dir` with its bytes and modification time.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>, SystemTime)> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let entry = entry.unwrap();
            let metadata = std::fs::symlink_metadata(entry.path()).unwrap();
            if metadata.is_dir() {
                folders.push(entry.path());
            } else {
                let bytes = std::fs::read(entry.path()).unwrap_or_default();
                files.push((entry.path(), bytes, metadata.modified().unwrap()));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn a_whole_session_writes_no_file() {
    let workspace = Workspace::new();
    let uri = workspace.uri("scene.ray");
    let text = "#include <part.ray>\neyep 0 -8 4\nlookp 0 0 0\nlight 1 point 0 -5 5\nsphere   gold 1 0 0 0\nheightfield terrain.hf\n";
    std::fs::write(workspace.inside().join("scene.ray"), text).unwrap();
    let before = snapshot(workspace.root.path());
    // Time enough that a rewrite would show in the modification times.
    std::thread::sleep(Duration::from_millis(20));

    let mut server = workspace.server();
    server.open(&uri, text);
    server.diagnostics(&uri, 1);
    let document = json!({"uri": uri});
    server.notify(
        "textDocument/didChange",
        change(
            &uri,
            2,
            Some(json!({"start": position(4, 0), "end": position(4, 0)})),
            "sphere 1 2 3\n",
        ),
    );
    server.diagnostics(&uri, 2);
    let options = json!({"tabSize": 4, "insertSpaces": false});
    let requests = [
        (
            "textDocument/formatting",
            json!({"textDocument": document, "options": options}),
        ),
        (
            "textDocument/rangeFormatting",
            json!({"textDocument": document, "options": options,
            "range": {"start": position(4, 0), "end": position(6, 0)}}),
        ),
        (
            "textDocument/codeAction",
            json!({"textDocument": document, "range": {"start": position(0, 0), "end": position(9, 0)},
            "context": {"diagnostics": []}}),
        ),
        (
            "textDocument/documentLink",
            json!({"textDocument": document}),
        ),
        (
            "textDocument/semanticTokens/full",
            json!({"textDocument": document}),
        ),
        (
            "workspace/executeCommand",
            json!({"command": "raykit.renderPreview", "arguments": [uri, {"width": 32}]}),
        ),
    ];
    for (method, params) in requests {
        let answer = server.request(method, params);
        assert!(answer.get("error").is_none(), "{method}: {answer}");
    }
    let rename = server.request(
        "textDocument/rename",
        json!({"textDocument": document, "position": position(5, 10), "newName": "brass"}),
    );
    assert!(
        rename["result"]["changes"]
            .as_object()
            .is_some_and(|c| c.len() == 2),
        "the edit reaches the include, as an answer only: {rename}"
    );
    server.notify("textDocument/didSave", json!({"textDocument": document}));
    server.notify("textDocument/didClose", json!({"textDocument": document}));
    server.stop();

    assert_eq!(
        snapshot(workspace.root.path()),
        before,
        "files changed or appeared"
    );
}

/// How long the soak below runs, in seconds: `RAYKIT_LSP_SOAK_SECONDS`, 60
/// by default (`cargo bench -p raykit-cli --bench lsp_soak` runs ten
/// minutes and prints the figures).
const SOAK_SECONDS: &str = "RAYKIT_LSP_SOAK_SECONDS";

#[test]
fn memory_stays_on_its_plateau_under_random_edits() {
    let seconds = std::env::var(SOAK_SECONDS)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
    let run = soak::soak(3_000, Duration::from_secs(seconds), Duration::from_secs(1));
    assert!(run.rss_kib.len() >= 9, "too few samples: {:?}", run.rss_kib);
    assert!(run.edits > 0 && run.requests > 0);
    let (first, last) = run.first_and_last_third_max();
    assert!(
        last * 2 <= first * 3,
        "resident memory grew: the first third peaked at {first} KiB, the last at {last} KiB: {:?}",
        run.rss_kib
    );
}

#[test]
fn requests_are_answered_while_many_documents_are_analysed() {
    let mut server = opened();
    // More large documents than the protocol library runs handlers at
    // once (four), and then a hover: their analyses must not hold it back.
    // Each is 20,000 spheres made by macros: quick to send, slow to analyse.
    let large = "#define S sphere 1 0 0 0\n#define R S S S S S S S S S S\n\
                 #define B R R R R R R R R R R\n#define T B B B B B B B B B B\n\
                 T T T T T T T T T T T T T T T T T T T T\n";
    let uris: Vec<String> = (0..6)
        .map(|i| format!("file:///tmp/raykit-lsp-abuse/large-{i}.ray"))
        .collect();
    for uri in &uris {
        server.open(uri, large);
    }
    assert_hover_works(&mut server, URI, 1);
    // Had the analyses held the handlers, the hover would have waited for
    // three of them to finish (the four running, then the two queued).
    let published_first = uris
        .iter()
        .filter(|uri| {
            server.pending.iter().any(|m| {
                m["method"] == "textDocument/publishDiagnostics"
                    && m["params"]["uri"] == uri.as_str()
            })
        })
        .count();
    assert!(
        published_first < 3,
        "the hover waited for {published_first} analyses"
    );
    for uri in &uris {
        server.diagnostics(uri, 1);
    }
    server.stop();
}
