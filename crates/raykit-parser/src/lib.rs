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
mod segments;
mod tree;

use std::cell::{Cell, RefCell};

use chumsky::Parser;
use raykit_diagnostics::Diagnostic;
use raykit_lexer::TokenKind;
use raykit_preprocessor::{PpToken, Preprocessed, TokenSource};
use raykit_span::{FileId, SourceDb, Span};

use crate::context::{OpenAggregate, TokenContext};
pub use crate::pieces::{Closing, Opening, Piece};
pub use crate::segments::{NothingAhead, ReadAhead, ReadSegment, Reading, SegmentReader};
pub use crate::tree::{TreeBuilder, MAX_PARSED_NESTING};

/// The syntax tree of one preprocessed file, and its syntax errors.
#[derive(Debug, Default)]
pub struct Parse {
    pub file: ast::File,
    pub diagnostics: Vec<Diagnostic>,
}

/// Parses the token stream of `root` (after preprocessing).
pub fn parse(pre: &Preprocessed, db: &SourceDb, root: FileId) -> Parse {
    parse_in_batches(pre, db, root, &Reading::DEFAULT)
}

/// As [`parse`], reading the tokens in the batches and segments of
/// `reading`, as [`parse_pieces_in_batches`] does. Both readings read in
/// the same batches: chumsky's errors depend a little on where a parse
/// starts, and the editor and `raykit check` must report the same ones.
pub fn parse_in_batches(
    pre: &Preprocessed,
    db: &SourceDb,
    root: FileId,
    reading: &Reading,
) -> Parse {
    let mut tree = TreeBuilder::default();
    let mut written = Written { pre, db, read: 0 };
    let diagnostics = read_file(
        &mut written,
        root,
        reading,
        &mut NothingAhead,
        &mut |piece| tree.push(piece),
    );
    Parse {
        file: tree.finish(),
        diagnostics,
    }
}

/// Reads `source` batch by batch, giving every piece to `hand_over` in
/// file order, and releasing each batch's tokens once read; returns the
/// syntax errors. The pieces are those [`parse`] builds its tree of.
pub fn parse_pieces(
    source: &mut TokenSource<'_>,
    root: FileId,
    hand_over: &mut dyn FnMut(Piece),
) -> Vec<Diagnostic> {
    parse_pieces_in_batches(
        source,
        root,
        &Reading::DEFAULT,
        &mut NothingAhead,
        hand_over,
    )
}

/// As [`parse_pieces`], in the batches and segments of `reading` (tests
/// use tiny ones, to cut the file at every place a batch can end), taking
/// the segments that `ahead` has read instead of reading them here.
pub fn parse_pieces_in_batches(
    source: &mut TokenSource<'_>,
    root: FileId,
    reading: &Reading,
    ahead: &mut dyn ReadAhead,
    hand_over: &mut dyn FnMut(Piece),
) -> Vec<Diagnostic> {
    read_file(source, root, reading, ahead, hand_over)
}

/// Where a parse takes its tokens from.
trait Supply {
    /// Makes at least `count` tokens pending, or all that are left, or
    /// those up to one written in the root after offset `past`.
    fn fill(&mut self, count: usize, past: u32);
    fn pending(&self) -> &[PpToken];
    fn release(&mut self, count: usize);
    /// See [`TokenSource::is_plain`]; only a token source can skip text.
    fn is_plain(&self) -> bool {
        false
    }
    /// See [`TokenSource::skip_plain`].
    fn skip_plain(&mut self, _to: u32, _tokens: usize) -> bool {
        false
    }
    fn preprocessed(&self) -> &Preprocessed;
    fn db(&self) -> &SourceDb;
}

impl Supply for TokenSource<'_> {
    fn fill(&mut self, count: usize, past: u32) {
        TokenSource::fill_to(self, count, past);
    }

    fn pending(&self) -> &[PpToken] {
        TokenSource::pending(self)
    }

    fn release(&mut self, count: usize) {
        TokenSource::release(self, count);
    }

    fn is_plain(&self) -> bool {
        TokenSource::is_plain(self)
    }

    fn skip_plain(&mut self, to: u32, tokens: usize) -> bool {
        TokenSource::skip_plain(self, to, tokens)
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
    fn fill(&mut self, _count: usize, _past: u32) {}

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

/// Reads the whole file, closing what it leaves open.
fn read_file(
    supply: &mut impl Supply,
    root: FileId,
    reading: &Reading,
    ahead: &mut dyn ReadAhead,
    hand_over: &mut dyn FnMut(Piece),
) -> Vec<Diagnostic> {
    let mut reader = Reader::new(supply.db(), root);
    let splits = reading.split_points(&supply.db().get(root).text);
    read_batches(
        &mut reader,
        supply,
        root,
        reading,
        &splits,
        None,
        ahead,
        hand_over,
    );
    reader.finish(supply.preprocessed(), hand_over)
}

/// Reads batches of `reading.batch` tokens (more when a batch has no place
/// to stop), so that the batches depend on the tokens alone, wherever they
/// come from. A batch that reaches a split point ends there if an item
/// surely starts there, and looks no further than the token after it;
/// else the split point is passed over. Stops at the end of the tokens,
/// or where a batch would start at `until` (true then).
#[expect(
    clippy::too_many_arguments,
    reason = "one loop serves the reading in order and the segment read ahead"
)]
fn read_batches(
    reader: &mut Reader,
    supply: &mut impl Supply,
    root: FileId,
    reading: &Reading,
    splits: &[u32],
    until: Option<u32>,
    ahead: &mut dyn ReadAhead,
    hand_over: &mut dyn FnMut(Piece),
) -> bool {
    let written = |t: &PpToken| t.is_written_in(root);
    let batch = reading.batch.max(1);
    let mut wanted = batch;
    // The first split point not yet passed.
    let mut next_split = 0;
    loop {
        supply.fill(1, u32::MAX);
        let written_first = supply.pending().first().filter(|t| written(t));
        if let Some(first) = written_first.map(|t| t.span.start) {
            next_split += splits[next_split..].partition_point(|&split| split < first);
            if splits.get(next_split) == Some(&first) {
                if until == Some(first) {
                    return true;
                }
                next_split += 1;
                // Segments read ahead are read inside an aggregate.
                let nested = !reader.open.borrow().is_empty();
                if nested && supply.is_plain() {
                    if let Some(read) = ahead.ready(next_split) {
                        if supply.skip_plain(read.end, read.tokens) {
                            ahead.hand_over();
                            reader.last_site = Some(read.last_site);
                            continue;
                        }
                    }
                }
            }
        }
        // One token more than the batch tells whether the batch is last.
        let past = splits.get(next_split).copied().unwrap_or(u32::MAX);
        supply.fill(wanted + 1, past);
        let pending = supply.pending();
        let looked_at = &pending[..pending.len().min(wanted + 1)];
        let mut window_len = looked_at.len().min(wanted);
        let mut last = pending.len() <= wanted;
        let mut split_at = None;
        let mut cut = false;
        if let Some(&split) = splits.get(next_split) {
            let reached = looked_at
                .iter()
                .position(|t| written(t) && t.span.start >= split);
            match reached {
                Some(at) if looked_at[at].span.start != split => {
                    next_split += 1;
                    continue;
                }
                Some(at) => split_at = Some(at),
                None => {}
            }
            let after = looked_at
                .iter()
                .position(|t| written(t) && t.span.start > split);
            if let Some(after) = after.filter(|&after| after < window_len) {
                window_len = after + 1;
                last = false;
                cut = true;
            }
        }
        let window = &pending[..window_len];
        let read = reader.batch(
            supply.preprocessed(),
            window,
            supply.db(),
            last,
            split_at,
            hand_over,
        );
        supply.release(read);
        if split_at.is_some_and(|at| read != at) {
            next_split += 1;
        }
        if last && read == window_len {
            return false;
        }
        // No place to stop: a batch twice as long, unless it was the split
        // point that cut it short (that one is passed over now).
        wanted = match read {
            0 if !cut => wanted.saturating_mul(2),
            0 => wanted,
            _ => batch,
        };
    }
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
        split: Option<usize>,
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
        match split.filter(|&at| is_safe_stop(kinds, &table, at)) {
            Some(at) => context.stop.set(at),
            None if !last => match last_safe_stop(kinds, &table) {
                Some(stop) => context.stop.set(stop),
                None => return 0,
            },
            None => {}
        }
        let (read, errors) = items::pieces(&context, table.clone())
            .parse(kinds)
            .into_output_errors();
        self.diagnostics.extend(
            errors
                .iter()
                .map(|e| errors::to_diagnostic(&context, &table, e)),
        );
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

/// Whether a batch may end before token `at` of `kinds` (see
/// [`last_safe_stop`]).
fn is_safe_stop(kinds: &[TokenKind], table: &items::Table<'_>, at: usize) -> bool {
    at + 2 <= kinds.len() && last_safe_stop(&kinds[..at + 2], table) == Some(at)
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
