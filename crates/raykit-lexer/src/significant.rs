//! The tokens a reader of scene text acts on, with the trivia between them
//! folded into one flag: whether a line break comes before the token
//! (which is all the preprocessor asks of trivia).

use crate::{lex, Token, TokenKind};

/// A token that is not trivia (whitespace, a line break, a comment).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignificantToken {
    pub token: Token,
    /// A line break comes between this token and the previous one (or the
    /// offset lexing started at). One inside a comment does not count.
    pub after_line_break: bool,
}

/// The significant tokens of `text[from..]`.
pub fn significant_tokens(text: &str, from: u32) -> impl Iterator<Item = SignificantToken> + '_ {
    let mut after_line_break = false;
    lex(&text[from as usize..], from).filter_map(move |token| match token.kind {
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
