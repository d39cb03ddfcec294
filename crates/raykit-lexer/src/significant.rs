//! The tokens a reader of scene text acts on, with the trivia between them
//! folded into one flag: whether a line break comes before the token
//! (which is all the preprocessor asks of trivia).

use logos::Logos;

use crate::{Token, TokenKind};

/// A token that is not trivia (whitespace, a line break, a comment).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignificantToken {
    pub token: Token,
    /// A line break comes between this token and the previous one (or the
    /// offset lexing started at). One inside a comment does not count.
    pub after_line_break: bool,
}

/// The significant tokens of `text[from..]`.
pub fn significant_tokens(text: &str, from: u32) -> SignificantTokens<'_> {
    SignificantTokens {
        lexer: TokenKind::lexer(&text[from as usize..]),
        base: from,
        after_line_break: false,
    }
}

/// The iterator [`significant_tokens`] returns.
pub struct SignificantTokens<'a> {
    lexer: logos::Lexer<'a, TokenKind>,
    base: u32,
    after_line_break: bool,
}

impl SignificantTokens<'_> {
    /// Steps over the blanks right after a token without asking the lexer:
    /// in a scene of numbers, every other token is a blank, and the
    /// lexer's dispatch costs more than the bytes. Comments are left to it.
    #[inline]
    fn skip_blanks(&mut self) {
        let mut blanks = 0;
        for &byte in self.lexer.remainder().as_bytes() {
            match byte {
                b' ' | b'\t' | b'\x0b' | b'\x0c' => {}
                b'\n' | b'\r' => self.after_line_break = true,
                _ => break,
            }
            blanks += 1;
        }
        self.lexer.bump(blanks);
    }
}

impl Iterator for SignificantTokens<'_> {
    type Item = SignificantToken;

    #[inline]
    fn next(&mut self) -> Option<SignificantToken> {
        loop {
            let token = Token::lexed(self.lexer.next()?, self.lexer.span(), self.base);
            match token.kind {
                TokenKind::Whitespace | TokenKind::Comment => continue,
                TokenKind::Newline => {
                    self.after_line_break = true;
                    continue;
                }
                _ => {}
            }
            let after_line_break = std::mem::take(&mut self.after_line_break);
            self.skip_blanks();
            return Some(SignificantToken {
                token,
                after_line_break,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::lex;

    /// What the significant tokens are by definition: the full lexer's
    /// tokens without trivia, each flagged by the line breaks before it.
    fn by_definition(text: &str, from: u32) -> Vec<SignificantToken> {
        let mut after_line_break = false;
        lex(&text[from as usize..], from)
            .filter_map(|token| match token.kind {
                TokenKind::Whitespace | TokenKind::Comment => None,
                TokenKind::Newline => {
                    after_line_break = true;
                    None
                }
                _ => Some(SignificantToken {
                    token,
                    after_line_break: std::mem::take(&mut after_line_break),
                }),
            })
            .collect()
    }

    fn scene_like() -> impl Strategy<Value = String> {
        let piece = prop_oneof![
            Just(" "),
            Just("\t"),
            Just("\x0b\x0c"),
            Just("\n"),
            Just("\r\n"),
            Just("\r"),
            Just("/* c\n */"),
            Just("/* open"),
            Just("#define A 1\\\n 2\n"),
            Just("sphere"),
            Just("red.1-x"),
            Just("0.4"),
            Just("-1e5"),
            Just("../a/b"),
            Just("("),
            Just("*"),
            Just("/"),
            Just("@"),
            Just("é"),
        ];
        prop::collection::vec(piece, 0..40).prop_map(|pieces| pieces.concat())
    }

    proptest! {
        #[test]
        fn same_tokens_as_the_full_lexer(text in scene_like(), cut in 0usize..200) {
            let from = (0..=cut.min(text.len())).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
            let from = from as u32;
            prop_assert_eq!(significant_tokens(&text, from).collect::<Vec<_>>(), by_definition(&text, from));
        }

        #[test]
        fn same_tokens_as_the_full_lexer_on_any_text(text in any::<String>()) {
            prop_assert_eq!(significant_tokens(&text, 0).collect::<Vec<_>>(), by_definition(&text, 0));
        }
    }

    #[test]
    fn trivia_folds_into_line_breaks() {
        let text = "a /* x\ny */ b\n\n  c";
        let tokens: Vec<_> = significant_tokens(text, 0)
            .map(|t| (&text[t.token.range()], t.after_line_break))
            .collect();
        assert_eq!(tokens, [("a", false), ("b", false), ("c", true)]);
        let from_mid: Vec<_> = significant_tokens(text, 13)
            .map(|t| t.after_line_break)
            .collect();
        assert_eq!(from_mid, [true]);
    }
}
