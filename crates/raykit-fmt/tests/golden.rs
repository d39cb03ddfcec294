//! Golden tests: each `tests/fmt/NAME.in.ray` formats to `NAME.out.ray`,
//! which is itself formatted. `broken` and `unclosed` hold input the
//! parser cannot make sense of: those regions come out byte for byte.

mod common;

use std::path::Path;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/fmt");

fn golden(name: &str) -> (String, String) {
    let dir = Path::new(GOLDEN);
    let read = |file: String| std::fs::read_to_string(dir.join(file)).unwrap();
    (
        read(format!("{name}.in.ray")),
        read(format!("{name}.out.ray")),
    )
}

fn assert_golden(name: &str) {
    let (input, expected) = golden(name);
    let path = Path::new(GOLDEN).join(format!("{name}.in.ray"));
    let formatted = common::assert_guarantees(name, &input, Some(&path));
    assert_eq!(formatted, expected, "{name}");
    assert_eq!(
        common::fmt(&expected, Some(&path)),
        expected,
        "{name}: output not stable"
    );
}

#[test]
fn style_rules() {
    assert_golden("style");
}

#[test]
fn comments_stay_where_they_were() {
    assert_golden("comments");
}

#[test]
fn preprocessor_lines_and_macros() {
    assert_golden("preprocessor");
}

#[test]
fn items_the_parser_rejects_are_kept_as_written() {
    assert_golden("broken");
    let (input, output) = golden("broken");
    for kept in ["sphere  1   2   3\n", "light 1 point   0 0 (1 +\n"] {
        assert!(input.contains(kept) && output.contains(kept), "{kept:?}");
    }
}

#[test]
fn an_aggregate_never_closed_is_kept_as_written() {
    assert_golden("unclosed");
    let (input, output) = golden("unclosed");
    let from = input.find("list").unwrap();
    assert!(output.ends_with(&input[from..]));
}

#[test]
fn layout_edge_cases() {
    let fmt = |text: &str| raykit_fmt::format(text, &raykit_fmt::FormatOptions::default());
    assert_eq!(fmt(""), "");
    assert_eq!(fmt("\n\n  \n"), "");
    assert_eq!(fmt("sphere 1 0 0 0"), "sphere 1 0 0 0\n");
    // No newline may be added inside an unterminated comment.
    assert_eq!(fmt("sphere 1 0 0 0 /* open"), "sphere 1 0 0 0 /* open");
    // A `#` after a token is no directive for cpp: it stays after it.
    assert_eq!(fmt("fov 45 #x\n"), "fov 45 #x\n");
    assert_eq!(fmt("fov 45\r\nscreen 1 1\r\n"), "fov 45\r\nscreen 1 1\r\n");
    let spaces = raykit_fmt::FormatOptions {
        indent: raykit_fmt::Indent::Spaces(2),
    };
    assert_eq!(
        raykit_fmt::format("list sphere 1 0 0 0 end", &spaces),
        "list\n  sphere 1 0 0 0\nend\n"
    );
}

#[test]
fn range_formatting_touches_only_the_items_in_range() {
    let text = "fov   45\nsphere   1 0 0 0\nscreen  1 1\n";
    let at = text.find("sphere").unwrap();
    let options = raykit_fmt::FormatOptions::default();
    let edit = raykit_fmt::format_range(text, &[], at..at + 3, &options).unwrap();
    let mut edited = text.to_owned();
    edited.replace_range(edit.range.clone(), &edit.new_text);
    assert_eq!(edited, "fov   45\nsphere 1 0 0 0\nscreen  1 1\n");
    let formatted = raykit_fmt::format(text, &options);
    assert_eq!(
        raykit_fmt::format_range(&formatted, &[], 0..formatted.len(), &options),
        None
    );
}
