//! Directive lines are read with C's token rules, not rayshade's: cpp sees
//! `X-1` as three tokens and `==` as one. The tokens are [`Tok`]s all the
//! same, so that macro expansion treats both kinds alike: identifiers are
//! `Name`, integers `Number`, `( ) , + - * / % ^` their own kinds, and every
//! other operator, string or character literal an `Error` token whose text
//! says what it is.

use raykit_lexer::TokenKind;
use raykit_span::{FileId, Span};

use crate::Tok;

/// Where the directive starting at `start` ends: at the first line break
/// that is neither escaped by a backslash nor inside a comment, or at the
/// end of the text. Also says where an unterminated comment begins.
pub(crate) fn directive_end(text: &str, start: usize) -> (usize, Option<usize>) {
    let bytes = text.as_bytes();
    let mut i = start;
    while i < bytes.len() {
        match bytes[i] {
            b'\n' | b'\r' => return (i, None),
            b'\\' if matches!(bytes.get(i + 1), Some(b'\n' | b'\r')) => {
                i += line_break_len(bytes, i + 1) + 1
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => match text[i + 2..].find("*/") {
                Some(close) => i += 2 + close + 2,
                None => return (bytes.len(), Some(i)),
            },
            quote @ (b'"' | b'\'') => i = literal_end(bytes, i, quote),
            _ => i += 1,
        }
    }
    (bytes.len(), None)
}

fn line_break_len(bytes: &[u8], at: usize) -> usize {
    match (bytes.get(at), bytes.get(at + 1)) {
        (Some(b'\r'), Some(b'\n')) => 2,
        (Some(b'\n' | b'\r'), _) => 1,
        _ => 0,
    }
}

/// The end of a string or character literal starting at `start`: after its
/// closing quote, or at the line break that cuts it short. Always on a
/// character boundary.
fn literal_end(bytes: &[u8], start: usize, quote: u8) -> usize {
    let mut i = start + 1;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' => {
                i += 1;
                if i < bytes.len() {
                    i += utf8_len(bytes[i]);
                }
            }
            b'\n' | b'\r' => return i,
            b if b == quote => return i + 1,
            b => i += utf8_len(b),
        }
    }
    bytes.len()
}

fn utf8_len(first_byte: u8) -> usize {
    match first_byte {
        0xF0.. => 4,
        0xE0.. => 3,
        0xC0.. => 2,
        _ => 1,
    }
}

/// Longest first: these are all the C operators of two or three characters
/// that a directive can use.
const MULTI_CHAR_PUNCTUATORS: &[&str] = &[
    "...", "<<=", ">>=", "##", "<<", ">>", "<=", ">=", "==", "!=", "&&", "||", "++", "--", "->",
    "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=",
];

/// Appends the C tokens of `text`, which starts at offset `base` of `file`.
/// Blanks, comments and backslash-newlines separate tokens and vanish.
pub(crate) fn scan(text: &str, base: u32, file: FileId, out: &mut Vec<Tok>) {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let start = i;
        let kind = match bytes[i] {
            b' ' | b'\t' | 0x0b | 0x0c | b'\r' | b'\n' => {
                i += 1;
                continue;
            }
            b'\\' if matches!(bytes.get(i + 1), Some(b'\n' | b'\r')) => {
                i += 1 + line_break_len(bytes, i + 1);
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i = text[i + 2..]
                    .find("*/")
                    .map_or(bytes.len(), |close| i + 2 + close + 2);
                continue;
            }
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                TokenKind::Name
            }
            b'0'..=b'9' => {
                i = pp_number_end(bytes, i);
                TokenKind::Number
            }
            b'.' if bytes.get(i + 1).is_some_and(u8::is_ascii_digit) => {
                i = pp_number_end(bytes, i);
                TokenKind::Number
            }
            quote @ (b'"' | b'\'') => {
                i = literal_end(bytes, i, quote);
                TokenKind::Error
            }
            b => match MULTI_CHAR_PUNCTUATORS
                .iter()
                .find(|p| text[i..].starts_with(**p))
            {
                Some(punctuator) => {
                    i += punctuator.len();
                    TokenKind::Error
                }
                None => {
                    i += utf8_len(b);
                    match b {
                        b'(' => TokenKind::LParen,
                        b')' => TokenKind::RParen,
                        b',' => TokenKind::Comma,
                        b'+' => TokenKind::Plus,
                        b'-' => TokenKind::Minus,
                        b'*' => TokenKind::Star,
                        b'/' => TokenKind::Slash,
                        b'%' => TokenKind::Percent,
                        b'^' => TokenKind::Caret,
                        _ => TokenKind::Error,
                    }
                }
            },
        };
        let i = i.min(bytes.len());
        out.push(Tok::written(
            kind,
            Span::new(file, base + start as u32, base + i as u32),
        ));
    }
}

/// A "preprocessing number": digits, letters, `_`, `.`, and a sign right
/// after an exponent letter. Whether it is a valid integer is decided only
/// when an `#if` needs its value.
fn pp_number_end(bytes: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < bytes.len() {
        match bytes[i] {
            b'e' | b'E' | b'p' | b'P' if matches!(bytes.get(i + 1), Some(b'+' | b'-')) => i += 2,
            b if b.is_ascii_alphanumeric() || b == b'_' || b == b'.' => i += 1,
            _ => break,
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(text: &str) -> Vec<(TokenKind, &str)> {
        let mut out = Vec::new();
        scan(text, 0, FileId(0), &mut out);
        out.iter()
            .map(|t| (t.kind, &text[t.span.range()]))
            .collect()
    }

    #[test]
    fn c_tokens() {
        use TokenKind::*;
        assert_eq!(
            texts("defined(X_1)&&A-1>=0x1Fu /* c */ || 'a' \"s\" 1e+5 ..."),
            vec![
                (Name, "defined"),
                (LParen, "("),
                (Name, "X_1"),
                (RParen, ")"),
                (Error, "&&"),
                (Name, "A"),
                (Minus, "-"),
                (Number, "1"),
                (Error, ">="),
                (Number, "0x1Fu"),
                (Error, "||"),
                (Error, "'a'"),
                (Error, "\"s\""),
                (Number, "1e+5"),
                (Error, "..."),
            ]
        );
    }

    #[test]
    fn continuations_and_unicode() {
        assert_eq!(
            texts("a\\\nb é"),
            vec![
                (TokenKind::Name, "a"),
                (TokenKind::Name, "b"),
                (TokenKind::Error, "é")
            ]
        );
        assert_eq!(
            texts("\"unterminated é"),
            vec![(TokenKind::Error, "\"unterminated é")]
        );
    }

    #[test]
    fn directive_ends() {
        assert_eq!(directive_end("#define A 1\nB", 0), (11, None));
        assert_eq!(directive_end("#define A \\\n 1\nB", 0), (14, None));
        assert_eq!(directive_end("#define A /* x\n y */ 1\nB", 0), (22, None));
        assert_eq!(directive_end("#define A /* x\n", 0), (15, Some(10)));
        assert_eq!(directive_end("#include \"a/*b\"\nB", 0), (15, None));
    }
}
