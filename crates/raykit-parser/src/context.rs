//! What the grammar needs to know about the token stream beyond kinds:
//! each token's text and where the user sees it.

use std::cell::{Cell, RefCell};

use chumsky::span::SimpleSpan;
use raykit_lexer::TokenKind;
use raykit_preprocessor::{ExpansionId, PpToken, Preprocessed};
use raykit_span::{SourceDb, Span};

use crate::pieces::Piece;

/// An aggregate whose `end` has not been read yet.
pub(crate) struct OpenAggregate {
    pub keyword: &'static str,
    /// Where its keyword is seen.
    pub site: Span,
    /// Where its item starts: at `name` for a named aggregate.
    pub start: Span,
    /// The expansion its keyword came from, for the notes of an error.
    pub expansion: ExpansionId,
}

pub(crate) struct TokenContext<'a> {
    pub tokens: &'a [PpToken],
    pub pre: &'a Preprocessed,
    pub db: &'a SourceDb,
    /// A zero-width span at the end of the root file, for "found the end".
    pub end_of_input: Span,
    /// How many expressions the parser is inside of right now.
    pub expression_depth: Cell<u32>,
    /// The aggregates the parser is inside of right now, innermost last.
    /// They outlive the tokens at hand: an aggregate may span many batches.
    pub open: &'a RefCell<Vec<OpenAggregate>>,
    /// No piece starts at or after this token index in this batch.
    pub stop: Cell<usize>,
    /// Takes each piece as soon as it is read, so that a batch's pieces
    /// are never held all at once.
    pub hand_over: RefCell<&'a mut dyn FnMut(Piece)>,
}

impl<'a> TokenContext<'a> {
    #[inline]
    pub fn text(&self, index: usize) -> &'a str {
        self.db.text(self.tokens[index].span)
    }

    #[inline]
    pub fn kind(&self, index: usize) -> Option<TokenKind> {
        self.tokens.get(index).map(|t| t.kind)
    }

    #[inline]
    pub fn site(&self, index: usize) -> Span {
        match self.tokens.get(index) {
            Some(token) => self.pre.site(token),
            None => self.end_of_input,
        }
    }

    /// The source span of a range of token indices.
    #[inline]
    pub fn span(&self, range: SimpleSpan) -> Span {
        if range.end > range.start {
            self.site(range.start).join(self.site(range.end - 1))
        } else {
            let at = self.site(range.start);
            Span::new(at.file, at.start, at.start)
        }
    }

    #[inline]
    pub fn number(&self, index: usize) -> f64 {
        crate::number::value(self.db.bytes(self.tokens[index].span))
    }
}
