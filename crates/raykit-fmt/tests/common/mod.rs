//! The formatter's four guarantees, checked on one text.

use std::path::Path;

use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};
use raykit_fmt::{format_file, FormatOptions, PreprocessOptions};
use raykit_lexer::TokenKind;

/// Formats `text` as `raykit fmt` would for a file at `path`.
pub fn fmt(text: &str, path: Option<&Path>) -> String {
    let options = FormatOptions::default();
    format_file(
        text,
        path,
        &PreprocessOptions::default(),
        &DiskLoader,
        &options,
    )
}

/// Asserts idempotence, the same tokens, the same comments and the same
/// scene for `text` and its formatted form. Returns the formatted text.
pub fn assert_guarantees(name: &str, text: &str, path: Option<&Path>) -> String {
    let once = fmt(text, path);
    let twice = fmt(&once, path);
    assert_eq!(once, twice, "{name}: formatting is not idempotent");
    assert_eq!(
        tokens(text, |kind| !kind.is_trivia()),
        tokens(&once, |kind| !kind.is_trivia()),
        "{name}: the tokens changed"
    );
    assert_eq!(
        tokens(text, is_comment),
        tokens(&once, is_comment),
        "{name}: a comment changed"
    );
    assert_eq!(
        scene_without_spans(text, path),
        scene_without_spans(&once, path),
        "{name}: the scene changed"
    );
    once
}

fn is_comment(kind: TokenKind) -> bool {
    matches!(kind, TokenKind::Comment | TokenKind::UnterminatedComment)
}

fn tokens(text: &str, keep: impl Fn(TokenKind) -> bool) -> Vec<(TokenKind, &str)> {
    raykit_lexer::tokenize(text)
        .into_iter()
        .filter(|token| keep(token.kind))
        .map(|token| (token.kind, &text[token.range()]))
        .collect()
}

/// The scene built from `text`, printed with every span blanked out: the
/// formatter moves text, so spans differ while the scene must not. (Debug
/// text also compares NaNs, which `PartialEq` would not.)
fn scene_without_spans(text: &str, path: Option<&Path>) -> String {
    let analysis = analyze(
        "scene",
        path.map(Path::to_path_buf),
        text.as_bytes().to_vec(),
        &AnalysisOptions::default(),
        &DiskLoader,
    );
    let printed = format!("{:?}", analysis.scene.scene);
    let mut out = String::with_capacity(printed.len());
    let mut rest = printed.as_str();
    while let Some(at) = rest.find("Span { file: ") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        let end = after.find('}').map_or(after.len(), |end| end + 1);
        out.push_str("Span");
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}
