//! Files nested far deeper than any real scene: the formatter finishes
//! without overflowing its stack, its output stays in proportion to its
//! input, and formatting stays idempotent and keeps every token.

use raykit_fmt::{format, FormatOptions};
use raykit_lexer::TokenKind;

fn significant(text: &str) -> Vec<(TokenKind, &str)> {
    raykit_lexer::tokenize(text)
        .into_iter()
        .filter(|token| !token.kind.is_trivia())
        .map(|token| (token.kind, &text[token.range()]))
        .collect()
}

/// Formats `text` twice and checks idempotence and the tokens; returns
/// the formatted text.
fn format_checked(text: &str) -> String {
    let options = FormatOptions::default();
    let once = format(text, &options);
    assert_eq!(significant(text), significant(&once), "the tokens changed");
    assert!(
        format(&once, &options) == once,
        "formatting is not idempotent"
    );
    once
}

#[test]
fn a_hundred_thousand_nested_lists_are_indented_at_most_64_levels() {
    let depth = 100_000;
    let text = format!(
        "{}sphere 1 0 0 0\n{}",
        "list ".repeat(depth),
        "end ".repeat(depth)
    );
    let formatted = format_checked(&text);
    let deepest = formatted
        .lines()
        .map(|line| line.len() - line.trim_start_matches('\t').len())
        .max();
    assert_eq!(deepest, Some(64));
    assert!(
        formatted.len() < 100 * text.len(),
        "{} bytes from {}",
        formatted.len(),
        text.len()
    );
    assert!(
        formatted.starts_with("list\n\tlist\n\t\tlist\n"),
        "{}",
        &formatted[..40]
    );
}

#[test]
fn an_expression_of_a_hundred_thousand_terms_is_kept_as_written() {
    let text = format!(
        "sphere   ({}) 0 0 0\nsphere   1 0 0 0\n",
        vec!["1"; 100_000].join("+")
    );
    let formatted = format_checked(&text);
    assert!(
        formatted.starts_with("sphere   ("),
        "the item too deep to check is kept"
    );
    assert!(
        formatted.ends_with("\nsphere 1 0 0 0\n"),
        "the next item is formatted"
    );
}

#[test]
fn a_hundred_thousand_nested_parentheses_are_kept_as_written() {
    let depth = 100_000;
    let text = format!(
        "sphere   {}1{} 0 0 0\n",
        "(".repeat(depth),
        ")".repeat(depth)
    );
    assert_eq!(format_checked(&text), text);
}
