//! The grammar of Rayshade 4.0 (GRAMMAR.md), written with chumsky over the
//! preprocessed token stream. [`parse`] yields the typed tree in [`ast`]
//! and every syntax error it found; one broken item never hides the next.

mod arity;
pub mod ast;
mod context;
mod errors;
mod expr;
mod grammar;
mod items;
mod number;

use std::cell::Cell;

use chumsky::Parser;
use raykit_diagnostics::Diagnostic;
use raykit_lexer::TokenKind;
use raykit_preprocessor::Preprocessed;
use raykit_span::{FileId, SourceDb, Span};

use crate::context::TokenContext;

/// The syntax tree of one preprocessed file, and its syntax errors.
#[derive(Debug, Default)]
pub struct Parse {
    pub file: ast::File,
    pub diagnostics: Vec<Diagnostic>,
}

/// Parses the token stream of `root` (after preprocessing).
pub fn parse(pre: &Preprocessed, db: &SourceDb, root: FileId) -> Parse {
    let end = db.get(root).text.len() as u32;
    let context = TokenContext {
        tokens: &pre.tokens,
        pre,
        db,
        end_of_input: Span::new(root, end, end),
        expression_depth: Cell::new(0),
        aggregate_depth: Cell::new(0),
    };
    let kinds: Vec<TokenKind> = pre.tokens.iter().map(|t| t.kind).collect();
    let (items, errors) = items::file(&context).parse(&kinds).into_output_errors();
    let mut diagnostics: Vec<Diagnostic> = errors
        .iter()
        .map(|e| errors::to_diagnostic(&context, e))
        .collect();
    diagnostics.sort_by_key(|d| (d.span.file, d.span.start));
    Parse {
        file: ast::File {
            items: items.unwrap_or_default(),
        },
        diagnostics,
    }
}
