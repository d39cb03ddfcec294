use super::*;
use proptest::prelude::*;

fn kinds(text: &str) -> Vec<(TokenKind, &str)> {
    tokenize(text)
        .into_iter()
        .filter(|t| !t.kind.is_trivia())
        .map(|t| (t.kind, &text[t.range()]))
        .collect()
}

#[test]
fn numbers_in_every_form() {
    for n in [
        "123", "123.", "123.45", ".5", "1e3", "1.5e-3", "1.E+2", ".5e2",
    ] {
        assert_eq!(kinds(n), vec![(TokenKind::Number, n)], "{n}");
    }
}

#[test]
fn signs_are_separate_tokens() {
    assert_eq!(
        kinds("1 - 1 -2"),
        vec![
            (TokenKind::Number, "1"),
            (TokenKind::Minus, "-"),
            (TokenKind::Number, "1"),
            (TokenKind::Minus, "-"),
            (TokenKind::Number, "2"),
        ]
    );
}

#[test]
fn names_keep_dots_dashes_and_underscores() {
    for n in [
        "s-1", "red.2", "my_surf", "a-b", "Sphere", "spherex", "wood2",
    ] {
        assert_eq!(kinds(n), vec![(TokenKind::Name, n)], "{n}");
    }
}

#[test]
fn keywords_and_synonyms() {
    for (text, kind) in [
        ("resolution", TokenKind::KwResolution),
        ("screen", TokenKind::KwScreen),
        ("poly", TokenKind::KwPoly),
        ("polygon", TokenKind::KwPolygon),
        ("reflective", TokenKind::KwReflective),
        ("transparent", TokenKind::KwTransparent),
        ("translucency", TokenKind::KwTranslucency),
        ("triangleuv", TokenKind::KwTriangleuv),
    ] {
        assert_eq!(kinds(text), vec![(kind, text)]);
        assert_eq!(TokenKind::keyword(text), Some(kind));
        assert_eq!(kind.keyword_text(), Some(text));
    }
    assert_eq!(TokenKind::keyword("spheres"), None);
    assert!(KEYWORDS.len() > 100);
}

#[test]
fn filenames() {
    for f in [
        "../img/mandrill.rle",
        "/usr/u/utah/img/mandrill.rle",
        "assets/testcard.img",
        "//host/x",
        "./a",
    ] {
        assert_eq!(kinds(f), vec![(TokenKind::Filename, f)], "{f}");
    }
    assert_eq!(kinds("planet.map"), vec![(TokenKind::Name, "planet.map")]);
    assert_eq!(
        kinds("length / 2"),
        vec![
            (TokenKind::Name, "length"),
            (TokenKind::Slash, "/"),
            (TokenKind::Number, "2")
        ]
    );
}

#[test]
fn comments_and_directives() {
    let text = "/* a * b */ sphere\n#define X(a) scale a \\\n a a\nX(1)";
    let all: Vec<_> = tokenize(text)
        .into_iter()
        .map(|t| (t.kind, &text[t.range()]))
        .collect();
    assert_eq!(all[0], (TokenKind::Comment, "/* a * b */"));
    assert!(all.contains(&(TokenKind::Directive, "#define X(a) scale a \\\n a a")));
}

#[test]
fn unterminated_comment_runs_to_the_end() {
    let text = "sphere /* never closed\n 1 2 3";
    let tokens = tokenize(text);
    let last = tokens.last().unwrap();
    assert_eq!(last.kind, TokenKind::UnterminatedComment);
    assert_eq!(last.end() as usize, text.len());
}

#[test]
fn stray_bytes_are_error_tokens() {
    assert_eq!(
        kinds("sphere @ 1"),
        vec![
            (TokenKind::KwSphere, "sphere"),
            (TokenKind::Error, "@"),
            (TokenKind::Number, "1")
        ]
    );
    assert_eq!(kinds("é"), vec![(TokenKind::Error, "é")]);
}

proptest! {
    #[test]
    fn tokens_cover_every_byte(text in any::<String>()) {
        let mut at = 0;
        for token in tokenize(&text) {
            prop_assert_eq!(token.start as usize, at);
            prop_assert!(token.len > 0);
            at = token.end() as usize;
        }
        prop_assert_eq!(at, text.len());
    }
}
