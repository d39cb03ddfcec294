//! The language server as an editor sees it: real JSON-RPC over the
//! spawned binary's standard input and output.

#[path = "support/lsp_client.rs"]
#[allow(
    dead_code,
    reason = "shared with the benchmark, which uses other parts"
)]
mod lsp_client;

use std::io::Write;
use std::time::Instant;

use lsp_client::{position, Server, PATIENCE};
use serde_json::{json, Value};

/// The error-level diagnostics (the linter adds warnings and hints).
fn errors(diagnostics: &[Value]) -> Vec<&Value> {
    diagnostics.iter().filter(|d| d["severity"] == 1).collect()
}

const URI: &str = "file:///tmp/raykit-lsp-test/scene.ray";

#[test]
fn diagnostics_follow_edits_and_the_server_exits() {
    let mut server = Server::start();
    let init = server.initialize(&["utf-16"]);
    assert_eq!(init["result"]["capabilities"]["positionEncoding"], "utf-16");
    server.open(URI, "eyep 0 -8 0\nsphere 1 2 3\n");
    let diagnostics = server.diagnostics(URI, 1);
    let diagnostics = errors(&diagnostics);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    assert_eq!(diagnostics[0]["code"], "syntax");
    assert_eq!(diagnostics[0]["range"]["start"], position(1, 0));
    assert_eq!(diagnostics[0]["range"]["end"], position(1, 12));
    assert!(diagnostics[0]["message"]
        .as_str()
        .unwrap()
        .contains("4 numbers, found 3"));

    // Insert the missing number: an incremental edit.
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2},
               "contentChanges": [{"range": {"start": position(1, 12), "end": position(1, 12)}, "text": " 4"}]}),
    );
    let after = server.diagnostics(URI, 2);
    assert_eq!(errors(&after), Vec::<&Value>::new());
    // The linter's findings come through the server too, as in `raykit check`.
    assert!(after.iter().any(|d| d["code"] == "no-light"), "{after:?}");
    server.stop();
}

#[test]
fn positions_count_utf16_or_utf8_as_negotiated() {
    // "é" is 2 bytes in UTF-8 and 1 unit in UTF-16.
    let text = "/* é */ sphere 1 2 3\n";
    for (encoding, column) in [("utf-16", 8), ("utf-8", 9)] {
        let mut server = Server::start();
        let init = server.initialize(&[encoding]);
        assert_eq!(init["result"]["capabilities"]["positionEncoding"], encoding);
        server.open(URI, text);
        let diagnostics = server.diagnostics(URI, 1);
        assert_eq!(
            diagnostics[0]["range"]["start"],
            position(0, column),
            "{encoding}"
        );
        server.stop();
    }
}

#[test]
fn hover_definition_references_symbols_and_tokens() {
    let text = "fov 45\nscreen 640 480\nsurface red diffuse 1 0 0\nsphere red 1 0 0 0\nsphere red 2 0 0 0\n";
    let mut server = Server::opened(URI, text);
    let document = json!({"uri": URI});

    let hover = server.request(
        "textDocument/hover",
        json!({"textDocument": document, "position": position(0, 1)}),
    );
    let contents = hover["result"]["contents"]["value"]
        .as_str()
        .unwrap()
        .to_owned();
    assert!(
        contents.contains("33.75° (hfov·y/x), which raykit draws") && contents.contains("34.52°"),
        "{contents}"
    );

    let definition = server.request(
        "textDocument/definition",
        json!({"textDocument": document, "position": position(3, 8)}),
    );
    assert_eq!(definition["result"]["uri"], URI);
    assert_eq!(definition["result"]["range"]["start"], position(2, 8));

    let references = server.request(
        "textDocument/references",
        json!({"textDocument": document, "position": position(2, 9), "context": {"includeDeclaration": true}}),
    );
    assert_eq!(references["result"].as_array().unwrap().len(), 3);

    let highlights = server.request(
        "textDocument/documentHighlight",
        json!({"textDocument": document, "position": position(4, 8)}),
    );
    assert_eq!(highlights["result"].as_array().unwrap().len(), 3);

    let symbols = server.request(
        "textDocument/documentSymbol",
        json!({"textDocument": document}),
    );
    let names: Vec<&str> = symbols["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, vec!["fov", "red"]);

    let tokens = server.request(
        "textDocument/semanticTokens/full",
        json!({"textDocument": document}),
    );
    let data = tokens["result"]["data"].as_array().unwrap();
    assert_eq!(data.len() % 5, 0);
    // The first token is `fov` at 0:0, three long, a keyword (type 0).
    assert_eq!(
        data[..5],
        [json!(0), json!(0), json!(3), json!(0), json!(0)]
    );
    server.stop();
}

#[test]
fn completion_signature_help_and_inlay_hints() {
    let text = "surface red diffuse 1 0 0\nfov 45\nscreen 640 480\nsphere 1.5 0 0 0\nlight 1 \n";
    let mut server = Server::opened(URI, text);
    let document = json!({"uri": URI});

    let completion = server.request(
        "textDocument/completion",
        json!({"textDocument": document, "position": position(4, 8)}),
    );
    let labels: Vec<&str> = completion["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["label"].as_str().unwrap())
        .collect();
    assert_eq!(
        labels,
        vec![
            "ambient",
            "point",
            "directional",
            "extended",
            "spot",
            "area"
        ]
    );

    let at_start = server.request(
        "textDocument/completion",
        json!({"textDocument": document, "position": position(0, 0)}),
    );
    let sphere = at_start["result"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["label"] == "sphere" && c["insertTextFormat"] == 2)
        .expect("a sphere snippet");
    assert_eq!(
        sphere["insertText"],
        "sphere ${1:radius} ${2:centre_x} ${3:centre_y} ${4:centre_z}"
    );

    let help = server.request(
        "textDocument/signatureHelp",
        json!({"textDocument": document, "position": position(3, 11)}),
    );
    assert_eq!(
        help["result"]["signatures"][0]["label"],
        "sphere [surface] radius x y z"
    );
    assert_eq!(
        help["result"]["activeParameter"], 1,
        "on the centre: {help}"
    );

    let hints = server.request(
        "textDocument/inlayHint",
        json!({"textDocument": document, "range": {"start": position(0, 0), "end": position(5, 0)}}),
    );
    let hints = hints["result"].as_array().unwrap();
    let at = |line: u32, character: u32| {
        hints
            .iter()
            .find(|h| h["position"] == position(line, character))
            .map(|h| h["label"].as_str().unwrap().to_owned())
    };
    assert_eq!(at(3, 7).as_deref(), Some("radius:"));
    assert_eq!(at(3, 11).as_deref(), Some("centre:"));
    // The program's hfov·y/x, which raykit draws.
    assert_eq!(at(1, 6).as_deref(), Some(" vfov 33.75°"));
    server.stop();
}

#[test]
fn rename_folding_selection_links_colours_actions_and_workspace_symbols() {
    let dir = std::env::temp_dir().join(format!("raykit-lsp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("part.ray"), "surface blue diffuse 0 0 1\n").unwrap();
    let scene = dir.join("scene.ray");
    let text = "#include \"part.ray\"\nsurface red\n\tdiffuse .8 .1 .1\nlist\n\tsphere red 1 0 0 0\n\tsphere blu 1 0 0 0\nend\n";
    std::fs::write(&scene, text).unwrap();
    let uri = format!("file://{}", scene.display());
    let part_uri = format!("file://{}", dir.join("part.ray").display());

    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(&uri, text);
    let diagnostics = server.diagnostics(&uri, 1);
    assert!(
        diagnostics.iter().any(|d| d["code"] == "undefined-name"),
        "{diagnostics:?}"
    );
    let document = json!({"uri": uri});

    let prepare = server.request(
        "textDocument/prepareRename",
        json!({"textDocument": document, "position": position(4, 9)}),
    );
    assert_eq!(prepare["result"]["start"], position(4, 8));
    let refused = server.request(
        "textDocument/prepareRename",
        json!({"textDocument": document, "position": position(4, 2)}),
    );
    assert!(
        refused.get("error").is_some(),
        "keywords cannot be renamed: {refused}"
    );
    let rename = server.request(
        "textDocument/rename",
        json!({"textDocument": document, "position": position(4, 9), "newName": "crimson"}),
    );
    assert_eq!(
        rename["result"]["changes"][&uri].as_array().unwrap().len(),
        2
    );
    let to_keyword = server.request(
        "textDocument/rename",
        json!({"textDocument": document, "position": position(4, 9), "newName": "wood"}),
    );
    assert!(to_keyword.get("error").is_some());

    let folds = server.request(
        "textDocument/foldingRange",
        json!({"textDocument": document}),
    );
    let folds: Vec<(u64, u64)> = folds["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["startLine"].as_u64().unwrap(),
                f["endLine"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(folds, vec![(1, 2), (3, 6)]);

    let selection = server.request(
        "textDocument/selectionRange",
        json!({"textDocument": document, "positions": [position(4, 12)]}),
    );
    let first = &selection["result"][0];
    assert_eq!(first["range"]["start"], position(4, 12), "the number");
    assert_eq!(
        first["parent"]["range"]["start"],
        position(4, 1),
        "the sphere"
    );
    assert_eq!(
        first["parent"]["parent"]["range"]["start"],
        position(3, 0),
        "the list"
    );

    let links = server.request(
        "textDocument/documentLink",
        json!({"textDocument": document}),
    );
    assert_eq!(links["result"][0]["target"], part_uri.as_str());

    let colors = server.request(
        "textDocument/documentColor",
        json!({"textDocument": document}),
    );
    let color = &colors["result"][0];
    assert_eq!(color["range"]["start"], position(2, 9));
    assert!((color["color"]["red"].as_f64().unwrap() - 0.8).abs() < 1e-6);
    let presentation = server.request(
        "textDocument/colorPresentation",
        json!({"textDocument": document, "color": {"red": 0.5, "green": 0.25, "blue": 1.0, "alpha": 1.0},
               "range": color["range"]}),
    );
    assert_eq!(presentation["result"][0]["label"], "0.5 0.25 1");

    let actions = server.request(
        "textDocument/codeAction",
        json!({"textDocument": document, "range": {"start": position(5, 8), "end": position(5, 11)}, "context": {"diagnostics": []}}),
    );
    let actions = actions["result"].as_array().unwrap();
    let fix = actions
        .iter()
        .find(|a| a["title"].as_str().unwrap().contains("blue"))
        .expect("a did-you-mean fix");
    assert_eq!(fix["edit"]["changes"][&uri][0]["newText"], "blue");

    let symbols = server.request("workspace/symbol", json!({"query": "re"}));
    let names: Vec<&str> = symbols["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"red"), "{names:?}");
    server.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn failures_are_protocol_errors_and_the_server_goes_on() {
    let mut server = Server::start_with(&[("RAYKIT_LSP_FAULT_INJECTION", "1")]);
    let early = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(0, 0)}),
    );
    assert_eq!(early["error"]["code"], -32002, "before initialize: {early}");
    server.initialize(&["utf-16"]);
    server.open(URI, "sphere 1 0 0 0\n");
    server.diagnostics(URI, 1);

    let crashed = server.request("raykit/panicForTesting", json!({}));
    assert_eq!(crashed["error"]["code"], -32603, "{crashed}");
    assert!(crashed["error"]["message"]
        .as_str()
        .unwrap()
        .contains("injected"));

    let unknown = server.request("raykit/noSuchMethod", json!({}));
    assert_eq!(unknown["error"]["code"], -32601, "{unknown}");

    server.send_raw("{this is not json");
    let mut deadline = Instant::now() + PATIENCE;
    let parse_error = loop {
        let message = server.next(deadline);
        if message["error"]["code"] == -32700 {
            break message;
        }
        server.pending.push(message);
        deadline = deadline.max(Instant::now());
    };
    assert!(
        parse_error["error"]["message"]
            .as_str()
            .unwrap()
            .contains("not JSON"),
        "{parse_error}"
    );
    // A header without a length, then a good request: the server goes on.
    write!(server.stdin, "Content-Type: nothing\r\n\r\n").unwrap();
    let out_of_range = server.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": URI}, "position": position(999, 999)}),
    );
    assert!(out_of_range.get("error").is_none(), "{out_of_range}");

    // Still serving after all of that.
    let symbols = server.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": URI}}),
    );
    assert!(symbols["result"].is_array(), "{symbols}");
    server.stop();
}

#[test]
fn formatting_applies_the_formatters_output() {
    let text = "surface red ambient .1 0 0 diffuse .8 .1 .1\nlist sphere red 1 0 0 0 end\n";
    let mut server = Server::opened(URI, text);
    let edits = server.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": false}}),
    );
    let edits = edits["result"].as_array().unwrap();
    assert_eq!(edits.len(), 1);
    let expected = raykit_fmt::format(text, &raykit_fmt::FormatOptions::default());
    assert_ne!(expected, text);
    assert_eq!(edits[0]["newText"], expected.as_str());
    assert_eq!(edits[0]["range"]["start"], position(0, 0));
    assert_eq!(edits[0]["range"]["end"], position(2, 0));

    let ranged = server.request(
        "textDocument/rangeFormatting",
        json!({"textDocument": {"uri": URI}, "range": {"start": position(1, 0), "end": position(1, 4)},
               "options": {"tabSize": 4, "insertSpaces": false}}),
    );
    let ranged = ranged["result"].as_array().unwrap();
    assert_eq!(ranged.len(), 1);
    // From the end of the surface (the space before the list) on: the
    // surface itself is left alone.
    assert_eq!(ranged[0]["range"]["start"], position(0, 43), "{ranged:?}");
    assert_eq!(ranged[0]["newText"], "\nlist\n\tsphere red 1 0 0 0\nend");

    // Where no raykit.toml says how to indent, the editor's options do.
    let spaced = server.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 2, "insertSpaces": true}}),
    );
    let two_spaces = raykit_fmt::FormatOptions {
        indent: raykit_fmt::Indent::Spaces(2),
    };
    assert_eq!(
        spaced["result"][0]["newText"],
        raykit_fmt::format(text, &two_spaces).as_str()
    );
    server.stop();
}

#[test]
fn semantic_token_deltas_carry_only_what_changed() {
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(URI, "sphere 1 0 0 0\nbox 0 0 0 1 1 1\n");
    server.diagnostics(URI, 1);
    let full = server.request(
        "textDocument/semanticTokens/full",
        json!({"textDocument": {"uri": URI}}),
    );
    let first_id = full["result"]["resultId"].as_str().unwrap().to_owned();
    let before = full["result"]["data"].as_array().unwrap().len();
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2},
               "contentChanges": [{"range": {"start": position(2, 0), "end": position(2, 0)}, "text": "plane 0 0 0 0 0 1\n"}]}),
    );
    server.diagnostics(URI, 2);
    let delta = server.request(
        "textDocument/semanticTokens/full/delta",
        json!({"textDocument": {"uri": URI}, "previousResultId": first_id}),
    );
    let edits = delta["result"]["edits"].as_array().unwrap();
    assert_eq!(edits.len(), 1, "{delta}");
    assert_eq!(edits[0]["start"], before, "appended after the old tokens");
    assert_eq!(edits[0]["deleteCount"], 0);
    assert_eq!(
        edits[0]["data"].as_array().unwrap().len(),
        7 * 5,
        "plane and six numbers"
    );
    server.stop();
}

#[test]
fn the_newest_edit_wins_and_raykit_toml_is_read() {
    let dir = std::env::temp_dir().join(format!("raykit-lsp-config-{}", std::process::id()));
    let lib = dir.join("lib");
    std::fs::create_dir_all(&lib).unwrap();
    std::fs::write(
        dir.join("raykit.toml"),
        "[preprocessor]\ninclude-dirs = [\"lib\"]\ndefines = [\"R=2\"]\n",
    )
    .unwrap();
    std::fs::write(lib.join("shapes.ray"), "#define BALL(r) sphere r 0 0 0\n").unwrap();
    let scene = dir.join("scene.ray");
    let uri = format!("file://{}", scene.display());

    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(&uri, "#include <shapes.ray>\nBALL(R)\n");
    let first = server.diagnostics(&uri, 1);
    assert_eq!(
        errors(&first),
        Vec::<&Value>::new(),
        "include dirs and defines from raykit.toml"
    );

    for version in 2..=30 {
        let text = if version == 30 {
            "sphere 1 0 0\n".to_owned()
        } else {
            format!("sphere {version} 0 0 0\n")
        };
        server.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]}),
        );
    }
    let last = server.diagnostics(&uri, 30);
    assert_eq!(
        errors(&last).len(),
        1,
        "the newest text is the one analysed: {last:?}"
    );
    server.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_limits_of_raykit_toml_apply_in_the_editor() {
    let dir = std::env::temp_dir().join(format!("raykit-lsp-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("raykit.toml"),
        "[limits]\nnesting-depth = 2\nexpansion-tokens = 30\n",
    )
    .unwrap();
    let uri = format!("file://{}", dir.join("scene.ray").display());
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(
        &uri,
        "list list list sphere 1 0 0 0 end end end\n#define S sphere 1 0 0 0\nS S S S S S S S\n",
    );
    let found = server.diagnostics(&uri, 1);
    let messages: Vec<&str> = errors(&found)
        .iter()
        .filter_map(|d| d["message"].as_str())
        .collect();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("nesting depth limit (2, `limits.nesting-depth` in raykit.toml)")),
        "{messages:?}"
    );
    let notes = Value::Array(found.clone()).to_string();
    assert!(notes.contains("limits.expansion-tokens"), "{notes}");
    server.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn define_surface_and_fix_all_actions() {
    let text = "light 1 point 0 0 5\nsphere shiny 1 0 0 0\n";
    let mut server = Server::opened(URI, text);
    let document = json!({"uri": URI});
    let actions = server.request(
        "textDocument/codeAction",
        json!({"textDocument": document, "range": {"start": position(1, 7), "end": position(1, 12)}, "context": {"diagnostics": []}}),
    );
    let actions = actions["result"].as_array().unwrap();
    let define = actions
        .iter()
        .find(|a| a["title"] == "Define surface `shiny`")
        .unwrap_or_else(|| panic!("{actions:?}"));
    assert_eq!(
        define["edit"]["changes"][URI][0]["range"]["start"],
        position(1, 0)
    );
    assert_eq!(
        define["edit"]["changes"][URI][0]["newText"],
        "surface shiny diffuse .8 .8 .8\n"
    );

    // The scene leaves eyep at its default: the linter's safe fix writes it out.
    let fix_all = server.request(
        "textDocument/codeAction",
        json!({"textDocument": document, "range": {"start": position(0, 0), "end": position(0, 0)},
               "context": {"diagnostics": [], "only": ["source.fixAll"]}}),
    );
    let fix_all = fix_all["result"].as_array().unwrap();
    assert_eq!(fix_all.len(), 1, "{fix_all:?}");
    assert_eq!(fix_all[0]["kind"], "source.fixAll");
    let edits = fix_all[0]["edit"]["changes"][URI].as_array().unwrap();
    assert!(
        edits
            .iter()
            .any(|e| e["newText"].as_str().unwrap().contains("eyep 0 -10 0")),
        "{edits:?}"
    );
    server.stop();
}

#[test]
fn preview_renders_the_buffer_and_a_newer_edit_cancels_it() {
    let text = "eyep 0 -8 2\nlookp 0 0 0\nscreen 320 240\nlight 1 point 5 -5 5\nsphere 1 0 0 0\n";
    let mut server = Server::opened(URI, text);
    let preview = server.request(
        "workspace/executeCommand",
        json!({"command": "raykit.renderPreview", "arguments": [URI, {"width": 64}]}),
    );
    let result = &preview["result"];
    assert_eq!(result["width"], 64, "{preview}");
    assert_eq!(result["height"], 48, "the scene's aspect");
    use base64::Engine as _;
    let png = base64::engine::general_purpose::STANDARD
        .decode(result["png"].as_str().unwrap())
        .unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    // A big preview, then an edit at once: the render is cancelled.
    let id = 9000;
    server.send(json!({"jsonrpc": "2.0", "id": id, "method": "workspace/executeCommand",
                       "params": {"command": "raykit.renderPreview", "arguments": [URI, {"width": 4096, "height": 4096}]}}));
    std::thread::sleep(std::time::Duration::from_millis(100));
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": text}]}),
    );
    let deadline = Instant::now() + PATIENCE;
    let cancelled = loop {
        let message = server.next(deadline);
        if message["id"] == id {
            break message;
        }
        server.pending.push(message);
    };
    assert_eq!(cancelled["error"]["code"], -32800, "{cancelled}");

    server.open("file:///tmp/raykit-lsp-test/broken.ray", "sphere 1 0 0\n");
    server.diagnostics("file:///tmp/raykit-lsp-test/broken.ray", 1);
    let broken = server.request(
        "workspace/executeCommand",
        json!({"command": "raykit.renderPreview", "arguments": ["file:///tmp/raykit-lsp-test/broken.ray"]}),
    );
    assert!(broken["result"]["png"].is_null());
    assert!(
        broken["result"]["errors"][0]
            .as_str()
            .unwrap()
            .starts_with("line 1: `sphere` takes a radius and a centre: 4 numbers, found 3"),
        "{broken}"
    );
    // Warnings come with a picture: here, a scene without a light.
    let unlit = "file:///tmp/raykit-lsp-test/unlit.ray";
    server.open(unlit, "eyep 0 -8 0\nsphere 1 0 0 0\n");
    let answer = server.request(
        "workspace/executeCommand",
        json!({"command": "raykit.renderPreview", "arguments": [unlit, {"width": 16}]}),
    );
    assert!(answer["result"]["png"].is_string(), "{answer}");
    let warnings = answer["result"]["warnings"].to_string();
    assert!(
        warnings.contains("line 2: this scene has objects but no light source"),
        "{warnings}"
    );
    server.stop();
}

#[test]
fn inlay_hint_kinds_follow_the_settings_and_crlf_tabs_count_right() {
    let text = "fov 45\r\nscreen 640 480\r\n\tsphere 1.5 0 0\r\n";
    let mut server = Server::opened(URI, text);
    let document = json!({"uri": URI});
    let range = json!({"start": position(0, 0), "end": position(3, 0)});
    let hints = |server: &mut Server| {
        let answer = server.request(
            "textDocument/inlayHint",
            json!({"textDocument": document, "range": range}),
        );
        answer["result"]
            .as_array()
            .unwrap()
            .iter()
            .map(|h| h["label"].as_str().unwrap().to_owned())
            .collect::<Vec<_>>()
    };
    let all = hints(&mut server);
    assert!(
        all.contains(&"radius:".to_owned()) && all.iter().any(|l| l.contains("vfov")),
        "{all:?}"
    );
    server.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"raykit": {"inlayHints": {"parameters": false}}}}),
    );
    // A round trip, so the notification has surely been handled.
    server.request(
        "textDocument/documentSymbol",
        json!({"textDocument": document}),
    );
    let values_only = hints(&mut server);
    assert!(
        !values_only.contains(&"radius:".to_owned()),
        "{values_only:?}"
    );
    assert!(
        values_only.iter().any(|l| l.contains("vfov")),
        "{values_only:?}"
    );

    // CRLF line ends and a tab: the short sphere's error is on line 2,
    // from the tab's end.
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": text}]}),
    );
    let diagnostics = server.diagnostics(URI, 2);
    let error = errors(&diagnostics)[0];
    assert_eq!(error["range"]["start"], position(2, 1));
    assert_eq!(error["range"]["end"], position(2, 15));
    server.stop();
}

#[test]
fn included_files_get_their_diagnostics_and_renames_reach_them() {
    let dir = std::env::temp_dir().join(format!("raykit-lsp-include-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("part.ray"),
        "surface gold diffuse 1 .8 0\nsphere 1 2 3\n",
    )
    .unwrap();
    let scene = dir.join("scene.ray");
    let text = "#include \"part.ray\"\nsphere gold 1 0 0 0\n";
    std::fs::write(&scene, text).unwrap();
    let uri = format!("file://{}", scene.display());
    let part = format!("file://{}", dir.join("part.ray").display());

    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(&uri, text);
    server.diagnostics(&uri, 1);
    let deadline = Instant::now() + PATIENCE;
    let in_part = loop {
        let message = server.next(deadline);
        if message["method"] == "textDocument/publishDiagnostics"
            && message["params"]["uri"] == part.as_str()
        {
            break message;
        }
        if let Some(i) = server.pending.iter().position(|m| {
            m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == part.as_str()
        }) {
            break server.pending.remove(i);
        }
        server.pending.push(message);
    };
    let errors_there = errors(in_part["params"]["diagnostics"].as_array().unwrap()).len();
    assert_eq!(errors_there, 1, "the short sphere in part.ray: {in_part}");

    let to_include = server.request(
        "textDocument/definition",
        json!({"textDocument": {"uri": uri}, "position": position(0, 12)}),
    );
    assert_eq!(to_include["result"]["uri"], part.as_str(), "{to_include}");

    let rename = server.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": uri}, "position": position(1, 8), "newName": "brass"}),
    );
    let changes = &rename["result"]["changes"];
    assert_eq!(changes[&uri].as_array().unwrap().len(), 1, "{rename}");
    assert_eq!(
        changes[&part].as_array().unwrap().len(),
        1,
        "the definition in the include: {rename}"
    );
    server.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn editor_settings_add_include_dirs_and_defines() {
    let dir = std::env::temp_dir().join(format!("raykit-lsp-settings-{}", std::process::id()));
    let lib = dir.join("lib");
    std::fs::create_dir_all(&lib).unwrap();
    std::fs::write(lib.join("shapes.ray"), "#define BALL(r) sphere r 0 0 0\n").unwrap();
    let uri = format!("file://{}", dir.join("scene.ray").display());
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(
        &uri,
        "light 1 point 0 0 5\n#include <shapes.ray>\nBALL(R)\n",
    );
    let before = server.diagnostics(&uri, 1);
    assert!(
        !errors(&before).is_empty(),
        "no include dir yet: {before:?}"
    );
    server.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"raykit": {"includeDirs": [lib.display().to_string()], "defines": ["R=2"]}}}),
    );
    let after = server.diagnostics(&uri, 1);
    assert_eq!(errors(&after), Vec::<&Value>::new(), "{after:?}");
    server.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edit_cancels_the_stale_analysis_of_a_large_scene() {
    // Large enough that even on a loaded machine the next edit arrives
    // while the first analysis is still preprocessing: an analysis is
    // stopped between stages, and a small scene finishes before that.
    let large = raykit_scenegen::spheres(400_000);
    let mut server = Server::start();
    server.initialize(&["utf-16"]);
    server.open(URI, &large);
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": "sphere 1 0 0\n"}]}),
    );
    let newest = server.diagnostics(URI, 2);
    assert_eq!(errors(&newest).len(), 1, "{newest:?}");
    let stale_published = server
        .pending
        .iter()
        .any(|m| m["method"] == "textDocument/publishDiagnostics" && m["params"]["version"] == 1);
    assert!(
        !stale_published,
        "the analysis of version 1 was stopped, not published"
    );
    server.stop();
}

#[test]
fn rule_findings_link_to_their_explanation() {
    let mut server = Server::opened(URI, "sphere 1 0 0 0\n");
    server.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": "sphere 1 0 0 0\n"}]}),
    );
    let diagnostics = server.diagnostics(URI, 2);
    let no_light = diagnostics
        .iter()
        .find(|d| d["code"] == "no-light")
        .unwrap_or_else(|| panic!("{diagnostics:?}"));
    assert_eq!(no_light["codeDescription"]["href"], "raykit-rule:no-light");
    let explanation = server.request("raykit/ruleExplanation", json!({"name": "no-light"}));
    let text = explanation["result"].as_str().unwrap();
    assert!(
        text.starts_with("RK401 no-light:") && text.contains("Bad:") && text.contains("Good:"),
        "{text}"
    );
    server.stop();
}
