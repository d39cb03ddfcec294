//! The grammar of Rayshade 4.0 (GRAMMAR.md), written with chumsky over the
//! preprocessed token stream. [`parse`] yields the typed tree in [`ast`]
//! and every syntax error it found; one broken item never hides the next.
//! [`parse_pieces`] reads a [`TokenSource`] batch by batch and hands each
//! piece over as it is read, holding neither all tokens nor the tree.

mod arity;
pub mod ast;
mod context;
mod errors;
mod expr;
mod grammar;
mod items;
mod number;
mod pieces;
mod tree;

use std::cell::{Cell, RefCell};

use chumsky::Parser;
use raykit_diagnostics::Diagnostic;
use raykit_lexer::TokenKind;
use raykit_preprocessor::{PpToken, Preprocessed, TokenSource};
use raykit_span::{FileId, SourceDb, Span};

use crate::context::{OpenAggregate, TokenContext};
pub use crate::pieces::{Closing, Opening, Piece};
pub use crate::tree::{TreeBuilder, MAX_PARSED_NESTING};

/// The syntax tree of one preprocessed file, and its syntax errors.
#[derive(Debug, Default)]
pub struct Parse {
    pub file: ast::File,
    pub diagnostics: Vec<Diagnostic>,
}

/// Parses the token stream of `root` (after preprocessing).
pub fn parse(pre: &Preprocessed, db: &SourceDb, root: FileId) -> Parse {
    parse_in_batches(pre, db, root, BATCH_TOKENS)
}

/// As [`parse`], reading the tokens in batches of `batch` as
/// [`parse_pieces_in_batches`] does.
pub fn parse_in_batches(pre: &Preprocessed, db: &SourceDb, root: FileId, batch: usize) -> Parse {
    let mut tree = TreeBuilder::default();
    let mut written = Written { pre, db, read: 0 };
    let diagnostics = read_in_batches(&mut written, root, batch, &mut |piece| tree.push(piece));
    Parse {
        file: tree.finish(),
        diagnostics,
    }
}

/// Tokens read at a time. Each batch builds the grammar's parsers anew
/// (about 130,000 instructions, 8 a token), and its tokens are held at
/// once: 16,384 of them take 330 KB, a sliver of a large scene's memory.
/// [`parse`] reads in the same batches as [`parse_pieces`]: chumsky's
/// errors depend a little on where a parse starts, and the editor and
/// `raykit check` must report the same ones.
const BATCH_TOKENS: usize = 1 << 14;

/// Reads `source` batch by batch, giving every piece to `hand_over` in
/// file order, and releasing each batch's tokens once read; returns the
/// syntax errors. The pieces are those [`parse`] builds its tree of.
pub fn parse_pieces(
    source: &mut TokenSource<'_>,
    root: FileId,
    hand_over: &mut dyn FnMut(Piece),
) -> Vec<Diagnostic> {
    parse_pieces_in_batches(source, root, BATCH_TOKENS, hand_over)
}

/// As [`parse_pieces`], with batches of `batch` tokens (tests use tiny
/// ones, to cut the file at every place a batch can end).
pub fn parse_pieces_in_batches(
    source: &mut TokenSource<'_>,
    root: FileId,
    batch: usize,
    hand_over: &mut dyn FnMut(Piece),
) -> Vec<Diagnostic> {
    read_in_batches(source, root, batch, hand_over)
}

/// Where a parse takes its tokens from.
trait Supply {
    /// Makes at least `count` tokens pending, or all that are left.
    fn fill(&mut self, count: usize);
    fn pending(&self) -> &[PpToken];
    fn release(&mut self, count: usize);
    fn preprocessed(&self) -> &Preprocessed;
    fn db(&self) -> &SourceDb;
}

impl Supply for TokenSource<'_> {
    fn fill(&mut self, count: usize) {
        TokenSource::fill(self, count);
    }

    fn pending(&self) -> &[PpToken] {
        TokenSource::pending(self)
    }

    fn release(&mut self, count: usize) {
        TokenSource::release(self, count);
    }

    fn preprocessed(&self) -> &Preprocessed {
        TokenSource::preprocessed(self)
    }

    fn db(&self) -> &SourceDb {
        TokenSource::db(self)
    }
}

/// Tokens already preprocessed, all of them.
struct Written<'a> {
    pre: &'a Preprocessed,
    db: &'a SourceDb,
    read: usize,
}

impl Supply for Written<'_> {
    fn fill(&mut self, _count: usize) {}

    fn pending(&self) -> &[PpToken] {
        &self.pre.tokens[self.read..]
    }

    fn release(&mut self, count: usize) {
        self.read += count;
    }

    fn preprocessed(&self) -> &Preprocessed {
        self.pre
    }

    fn db(&self) -> &SourceDb {
        self.db
    }
}

/// Reads batches of `batch` tokens (more when a batch has no place to
/// stop), so that the batches depend on the tokens alone, wherever they
/// come from.
fn read_in_batches(
    supply: &mut impl Supply,
    root: FileId,
    batch: usize,
    hand_over: &mut dyn FnMut(Piece),
) -> Vec<Diagnostic> {
    let mut reader = Reader::new(supply.db(), root);
    let mut wanted = batch.max(1);
    loop {
        // One token more than the batch tells whether the batch is last.
        supply.fill(wanted + 1);
        let pending = supply.pending();
        let last = pending.len() <= wanted;
        let window = &pending[..wanted.min(pending.len())];
        let window_len = window.len();
        let read = reader.batch(supply.preprocessed(), window, supply.db(), last, hand_over);
        supply.release(read);
        if last {
            break;
        }
        wanted = if read == 0 {
            window_len * 2
        } else {
            batch.max(1)
        };
    }
    reader.finish(supply.preprocessed(), hand_over)
}

/// What the parse knows across batches.
struct Reader {
    open: RefCell<Vec<OpenAggregate>>,
    /// The kinds of a batch's tokens, the parser's input. Kept from batch
    /// to batch: a new vector each time would be a fresh page each time,
    /// and the allocator gives an empty page back to the system at once
    /// (see raykit-cli's `memory.rs`), so every batch would touch new
    /// memory (2 MiB under transparent huge pages) for its 16 KiB.
    kinds: Vec<TokenKind>,
    diagnostics: Vec<Diagnostic>,
    end_of_input: Span,
    /// Where the last token read is seen.
    last_site: Option<Span>,
}

impl Reader {
    fn new(db: &SourceDb, root: FileId) -> Self {
        let end = db.get(root).text.len() as u32;
        Reader {
            open: RefCell::default(),
            kinds: Vec::new(),
            diagnostics: Vec::new(),
            end_of_input: Span::new(root, end, end),
            last_site: None,
        }
    }

    /// Parses the pieces of `tokens` up to a place where a piece surely
    /// starts (all of them if `last`); returns how many tokens were read.
    fn batch(
        &mut self,
        pre: &Preprocessed,
        tokens: &[PpToken],
        db: &SourceDb,
        last: bool,
        hand_over: &mut dyn FnMut(Piece),
    ) -> usize {
        let kinds = &mut self.kinds;
        kinds.clear();
        kinds.extend(tokens.iter().map(|t| t.kind));
        let context = TokenContext {
            tokens,
            pre,
            db,
            end_of_input: self.end_of_input,
            expression_depth: Cell::new(0),
            open: &self.open,
            stop: Cell::new(kinds.len()),
            hand_over: RefCell::new(hand_over),
        };
        let table = std::rc::Rc::new(items::table(&context));
        if !last {
            match last_safe_stop(kinds, &table) {
                Some(stop) => context.stop.set(stop),
                None => return 0,
            }
        }
        let (read, errors) = items::pieces(&context, table)
            .parse(kinds)
            .into_output_errors();
        self.diagnostics
            .extend(errors.iter().map(|e| errors::to_diagnostic(&context, e)));
        let read = read.unwrap_or_default();
        if read > 0 {
            self.last_site = Some(context.site(read - 1));
        }
        read
    }

    /// Closes the aggregates the file left open, innermost first.
    fn finish(self, pre: &Preprocessed, hand_over: &mut dyn FnMut(Piece)) -> Vec<Diagnostic> {
        let Reader {
            open,
            mut diagnostics,
            last_site,
            ..
        } = self;
        for opened in open.into_inner().into_iter().rev() {
            diagnostics.push(errors::no_end(pre, &opened));
            let last = last_site.unwrap_or(opened.site);
            hand_over(Piece::Close(Closing {
                end: None,
                transforms: Box::default(),
                textures: Box::default(),
                object: opened.site.join(last),
                item: opened.start.join(last),
            }));
        }
        diagnostics.sort_by_key(|d| (d.span.file, d.span.start));
        diagnostics
    }
}

/// The last token of `kinds` before which a batch may end: one that
/// starts an item and cannot belong to the item before it (that item ends
/// in a number or `)`, and no parenthesis is open: a broken expression is
/// skipped up to its closing one, keywords and all), with a token after it
/// to look at. `None` if there is none.
fn last_safe_stop(kinds: &[TokenKind], table: &items::Table<'_>) -> Option<usize> {
    let mut open_parentheses = 0_usize;
    let mut stop = None;
    for i in 1..kinds.len().saturating_sub(1) {
        match kinds[i - 1] {
            TokenKind::LParen => open_parentheses += 1,
            TokenKind::RParen => open_parentheses = open_parentheses.saturating_sub(1),
            _ => {}
        }
        if open_parentheses == 0
            && table.starts_item(kinds[i])
            && matches!(kinds[i - 1], TokenKind::Number | TokenKind::RParen)
        {
            stop = Some(i);
        }
    }
    stop
}
