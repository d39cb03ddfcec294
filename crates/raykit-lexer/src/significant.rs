//! The tokens a reader of scene text acts on, with the trivia between them
//! folded into one flag: whether a line break comes before the token
//! (which is all the preprocessor asks of trivia).

use logos::Logos;

use crate::TokenKind;

/// A token that is not trivia (whitespace, a line break, a comment).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignificantToken {
    pub kind: TokenKind,
    /// A line break comes between this token and the previous one (or the
    /// offset lexing started at). One inside a comment does not count.
    pub after_line_break: bool,
    pub start: u32,
    pub end: u32,
}

/// The significant tokens of `text[from..]`, lexed here.
pub fn significant_tokens(text: &str, from: u32) -> SignificantTokens<'_> {
    SignificantTokens {
        tokens: TokenKind::lexer(&text[from as usize..]).spanned(),
        base: from,
    }
}

/// See [`significant_tokens`].
pub struct SignificantTokens<'a> {
    tokens: logos::SpannedIter<'a, TokenKind>,
    base: u32,
}

impl Iterator for SignificantTokens<'_> {
    type Item = SignificantToken;

    #[inline]
    fn next(&mut self) -> Option<SignificantToken> {
        let mut after_line_break = false;
        loop {
            let (kind, range) = self.tokens.next()?;
            match kind.unwrap_or(TokenKind::Error) {
                TokenKind::Whitespace | TokenKind::Comment => {}
                TokenKind::Newline => after_line_break = true,
                kind => {
                    return Some(SignificantToken {
                        kind,
                        after_line_break,
                        start: self.base + range.start as u32,
                        end: self.base + range.end as u32,
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trivia_folds_into_line_breaks() {
        let text = "a /* x\ny */ b\n\n  c";
        let tokens: Vec<_> = significant_tokens(text, 0)
            .map(|t| (&text[t.start as usize..t.end as usize], t.after_line_break))
            .collect();
        assert_eq!(tokens, [("a", false), ("b", false), ("c", true)]);
        let from_mid: Vec<_> = significant_tokens(text, 13)
            .map(|t| t.after_line_break)
            .collect();
        assert_eq!(from_mid, [true]);
    }
}
