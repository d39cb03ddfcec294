//! Reading a large scene on two threads. Its root file is cut, at fixed
//! places that depend on its text alone, into segments; every reading
//! (the editor's, `raykit check`'s, on one thread or two) ends a batch at
//! each cut that falls where an item surely starts, so that all of them
//! read the same batches and report the same errors. Any segment but the
//! first and the last may then be read ahead ([`SegmentReader`]), on
//! another thread or this one, while the reader in order reads another;
//! that reader takes the pieces read ahead ([`ReadAhead`]) instead of
//! reading the segment again, when that reading is the one it would have
//! made itself.
//!
//! The segment read ahead is read as plain tokens of the root's text,
//! inside an aggregate. That stands in for reading it here only when
//! nothing in it needs the preprocessor (no directive, no stray
//! character; no macro defined when it starts, which the token source
//! knows: [`raykit_preprocessor::TokenSource::skip_plain`]), when it is
//! inside an aggregate here too, and when its pieces are all whole items
//! without errors. Anything else, and this reader reads the segment itself.

use raykit_lexer::significant::{significant_tokens, SignificantToken};
use raykit_lexer::TokenKind;
use raykit_preprocessor::{ExpansionId, PpToken, Preprocessed};
use raykit_span::{FileId, SourceDb, Span};

use crate::context::OpenAggregate;
use crate::{read_batches, Piece, Reader, Supply};

/// How a reading cuts a file and batches its tokens.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reading {
    /// Tokens read at a time (more when a batch has no place to stop).
    pub batch: usize,
    /// Root files smaller than this are one segment.
    pub split_files_from: usize,
    /// How long a segment is, up to the next line start.
    pub split_unit: usize,
}

impl Reading {
    /// Each batch builds the grammar's parsers anew (about 130,000
    /// instructions, 8 a token), and its tokens are held at once: 16,384
    /// of them take 330 KB, a sliver of a large scene's memory. Segments
    /// of 32 KB: the pieces read ahead wait a few hundred kilobytes at
    /// most, and they stay in memory already touched (larger segments
    /// measured slower, the second thread zeroing fresh pages for them),
    /// while a segment is still many times the cost of building a batch's
    /// parsers.
    pub const DEFAULT: Reading = Reading {
        batch: 1 << 14,
        split_files_from: 1 << 20,
        split_unit: 32 << 10,
    };

    /// How long a segment is, up to the line start after it.
    pub fn segment_bytes(&self) -> usize {
        self.split_unit.max(1)
    }

    /// Where the segments of `text` start, but the first (at 0). The last
    /// segment is never read ahead: it reaches the end of the file, where
    /// the aggregates close.
    pub fn split_points(&self, text: &str) -> Vec<u32> {
        let mut points = Vec::new();
        if text.len() < self.split_files_from {
            return points;
        }
        let bytes = text.as_bytes();
        let mut at = 0;
        loop {
            at += self.segment_bytes();
            // The first character of the next line that is not a blank.
            let line_end = bytes
                .get(at..)
                .and_then(|rest| rest.iter().position(|&b| b == b'\n'));
            let Some(line_end) = line_end else {
                break;
            };
            at += line_end + 1;
            while matches!(bytes.get(at), Some(b' ' | b'\t' | b'\r')) {
                at += 1;
            }
            if at >= bytes.len() {
                break;
            }
            points.push(at as u32);
        }
        points
    }
}

/// What reading a segment ahead found, for the reader that skips it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadSegment {
    /// Its tokens, as the preprocessor would have counted them.
    pub tokens: usize,
    /// Where the segment's last token is seen.
    pub last_site: Span,
    /// Where the next segment starts.
    pub end: u32,
}

/// Segments read ahead, offered to the reader of the file in order.
pub trait ReadAhead {
    /// Segment `index`, read ahead, if it was and could stand in for
    /// reading it here. Asked in increasing order of `index`; any segment
    /// offered before and not handed over is dropped.
    fn ready(&mut self, index: usize) -> Option<ReadSegment>;

    /// Hands over the pieces of the segment [`ReadAhead::ready`] offered
    /// last, to wherever this reading's pieces go.
    fn hand_over(&mut self);
}

/// The reading without help: every segment is read here.
pub struct NothingAhead;

impl ReadAhead for NothingAhead {
    fn ready(&mut self, _index: usize) -> Option<ReadSegment> {
        None
    }

    fn hand_over(&mut self) {}
}

/// Reads the segments of `root` that may be read ahead (see
/// [`Reading::split_points`]), as plain tokens inside an aggregate; keeps
/// its buffers from one segment to the next, so that reading them does
/// not touch new memory each time.
pub struct SegmentReader<'a> {
    db: &'a SourceDb,
    root: FileId,
    reading: Reading,
    splits: Vec<u32>,
    tokens: Vec<PpToken>,
    kinds: Vec<TokenKind>,
}

impl<'a> SegmentReader<'a> {
    pub fn new(db: &'a SourceDb, root: FileId, reading: Reading) -> Self {
        SegmentReader {
            db,
            root,
            reading,
            splits: reading.split_points(&db.get(root).text),
            tokens: Vec::new(),
            kinds: Vec::new(),
        }
    }

    pub fn reading(&self) -> &Reading {
        &self.reading
    }

    /// The indices of the segments that may be read ahead, in order: all
    /// but the first and the last (0 is the first).
    pub fn segments(&self) -> std::ops::Range<usize> {
        1..self.splits.len()
    }

    /// Reads segment `index`, giving its pieces to `hand_over`. `None` when
    /// that reading could not stand in for reading the segment in order:
    /// its text needs the preprocessor, a piece is not a whole item or has
    /// an error, or no batch of it ends where the next segment starts.
    pub fn read(&mut self, index: usize, hand_over: &mut dyn FnMut(Piece)) -> Option<ReadSegment> {
        let (db, root) = (self.db, self.root);
        let start = *self.splits.get(index.checked_sub(1)?)?;
        let end = *self.splits.get(index)?;
        let mut supply = plain_tokens(db, root, start, end, std::mem::take(&mut self.tokens));
        supply.fill(1, start);
        let mut reader = Reader::new(db, root);
        reader.kinds = std::mem::take(&mut self.kinds);
        let unknown = Span::new(root, start, start);
        reader.open.borrow_mut().push(OpenAggregate {
            keyword: "",
            site: unknown,
            start: unknown,
            expansion: ExpansionId::NONE,
        });
        let starts_there = supply.pending.first().map(|t| t.span.start) == Some(start);
        let mut whole_items = true;
        let reached_end = starts_there
            && read_batches(
                &mut reader,
                &mut supply,
                root,
                &self.reading,
                &self.splits,
                Some(end),
                &mut NothingAhead,
                &mut |piece| {
                    whole_items &= matches!(piece, Piece::Item(_) | Piece::Instance { .. });
                    hand_over(piece);
                },
            );
        let clean = reached_end && supply.plain && whole_items && reader.diagnostics.is_empty();
        let read = ReadSegment {
            tokens: supply.released,
            last_site: reader.last_site.unwrap_or(unknown),
            end,
        };
        self.kinds = reader.kinds;
        self.tokens = supply.pending;
        self.tokens.clear();
        clean.then_some(read)
    }
}

/// The root's tokens from an offset on, as the preprocessor makes them
/// while no macro is defined, up to the first token it would have to act
/// on (then `plain` is false).
struct PlainTokens<'a, I> {
    db: &'a SourceDb,
    root: FileId,
    tokens: I,
    pending: Vec<PpToken>,
    released: usize,
    plain: bool,
    ended: bool,
    /// The segment's end: the token that starts past it is the last taken.
    /// A segment whose batches would not end there is not read further: a
    /// scene whose items stand outside every aggregate would otherwise be
    /// lexed to its end, for nothing.
    until: u32,
    /// No expansions, no includes: sites are spans.
    preprocessed: Preprocessed,
}

/// Plain tokens from `from` to the first past `until`, pending in
/// `buffer` (emptied first).
fn plain_tokens(
    db: &SourceDb,
    root: FileId,
    from: u32,
    until: u32,
    mut buffer: Vec<PpToken>,
) -> PlainTokens<'_, impl Iterator<Item = SignificantToken> + '_> {
    buffer.clear();
    PlainTokens {
        db,
        root,
        tokens: significant_tokens(&db.get(root).text, from),
        pending: buffer,
        released: 0,
        plain: true,
        ended: false,
        until,
        preprocessed: Preprocessed {
            root,
            ..Preprocessed::default()
        },
    }
}

impl<I: Iterator<Item = SignificantToken>> Supply for PlainTokens<'_, I> {
    fn fill(&mut self, count: usize, past: u32) {
        let past_it = |pending: &[PpToken]| pending.last().is_some_and(|t| t.span.start > past);
        while self.pending.len() < count && !self.ended && !past_it(&self.pending) {
            let Some(SignificantToken { token, .. }) = self.tokens.next() else {
                self.ended = true;
                break;
            };
            if matches!(
                token.kind,
                TokenKind::Directive | TokenKind::UnterminatedComment | TokenKind::Error
            ) {
                self.plain = false;
                self.ended = true;
                break;
            }
            self.pending.push(PpToken {
                kind: token.kind,
                span: Span::new(self.root, token.start, token.end()),
                expansion: ExpansionId::NONE,
            });
            if token.start > self.until {
                self.ended = true;
            }
        }
    }

    fn pending(&self) -> &[PpToken] {
        &self.pending
    }

    fn release(&mut self, count: usize) {
        self.pending.drain(..count);
        self.released += count;
    }

    fn preprocessed(&self) -> &Preprocessed {
        &self.preprocessed
    }

    fn db(&self) -> &SourceDb {
        self.db
    }
}

#[cfg(test)]
mod tests {
    use raykit_span::SourceFile;

    use super::*;

    #[test]
    fn a_segment_outside_every_aggregate_is_read_no_further_than_its_end() {
        // Items at the top level, as the SPD's scenes write them: read as
        // if inside an aggregate, a `surface` is no item, and no batch ends
        // at the segment's end. The reading must stop there rather than
        // read, and hand over, the rest of the file.
        let mut text = String::new();
        for i in 0..2_000 {
            text +=
                &format!("surface s{i}\n    diffuse .5 .5 .5\npolygon s{i}\n0 0 0 1 0 0 0 1 {i}\n");
        }
        let mut db = SourceDb::new();
        let root = db.add(SourceFile::from_text("top.ray", None, text.as_str()));
        let reading = Reading {
            batch: 64,
            split_files_from: 0,
            split_unit: 400,
        };
        let mut reader = SegmentReader::new(&db, root, reading);
        let segments = reader.segments();
        assert!(segments.len() > 100, "{segments:?}");
        let mut pieces = 0;
        let read = reader.read(1, &mut |_| pieces += 1);
        assert!(
            read.is_none(),
            "such a segment cannot stand in for reading it in order"
        );
        // The items of one segment (about 400 bytes, a few dozen items at
        // most), not the file's 4,000.
        assert!(pieces < 50, "{pieces} pieces read for one segment");
    }
}
