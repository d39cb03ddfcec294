//! Parses scene text through the real preprocessor.
#![allow(dead_code)]

use std::path::Path;

use proptest::prelude::*;
use std::cell::RefCell;

use raykit_parser::{
    ast, parse, parse_in_batches, parse_pieces_in_batches, NothingAhead, Parse, Piece, ReadAhead,
    ReadSegment, Reading, SegmentReader, TreeBuilder,
};
use raykit_preprocessor::{preprocess, DiskLoader, Options, TokenSource};
use raykit_span::{FileId, SourceDb, SourceFile};

pub struct Parsed {
    pub parse: Parse,
    pub db: SourceDb,
}

impl Parsed {
    pub fn items(&self) -> &[ast::Item] {
        &self.parse.file.items
    }

    pub fn messages(&self) -> Vec<String> {
        self.parse
            .diagnostics
            .iter()
            .map(|d| d.message.clone())
            .collect()
    }

    /// The text each diagnostic points at.
    pub fn error_texts(&self) -> Vec<&str> {
        self.parse
            .diagnostics
            .iter()
            .map(|d| self.db.text(d.span))
            .collect()
    }
}

pub fn parse_text(text: &str) -> Parsed {
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_text("test.ray", None, text));
    let pre = preprocess(&mut db, root, &Options::default(), &DiskLoader);
    assert!(
        pre.diagnostics.is_empty(),
        "preprocessor: {:?}",
        pre.diagnostics
    );
    let parse = parse(&pre, &db, root);
    Parsed { parse, db }
}

/// Parses text that must be free of errors and returns its one item.
pub fn only_item(text: &str) -> ast::ItemKind {
    let parsed = parse_text(text);
    assert_eq!(parsed.messages(), Vec::<String>::new(), "in {text:?}");
    assert_eq!(
        parsed.items().len(),
        1,
        "in {text:?}: {:#?}",
        parsed.items()
    );
    parsed.items()[0].kind.clone()
}

pub fn number(expr: &ast::Expr) -> f64 {
    match expr.kind {
        ast::ExprKind::Number(value) => value,
        ref other => panic!("not a number: {other:?}"),
    }
}

/// Readings in one segment, in batches of each of `sizes` tokens.
pub fn in_batches(sizes: &[usize]) -> Vec<Reading> {
    sizes
        .iter()
        .map(|&batch| Reading {
            batch,
            ..Reading::DEFAULT
        })
        .collect()
}

/// Readings of files of any size cut into segments of about `unit` bytes
/// (a few tokens), in batches of each of `sizes` tokens.
pub fn cut(unit: usize, sizes: &[usize]) -> Vec<Reading> {
    sizes
        .iter()
        .map(|&batch| Reading {
            batch,
            split_files_from: 0,
            split_unit: unit,
        })
        .collect()
}

/// Parses `bytes` whole, then in each of `readings`: from preprocessed
/// tokens, straight from a [`TokenSource`], and (for a file cut into
/// segments) from one taking the segments read ahead ([`ReadHere`]).
/// Fails unless every reading builds the tree of the whole parse, the
/// three ways of one reading report the same errors, and none leaves a
/// token unread. Gives how many segments were taken as read ahead.
pub fn check_readings(
    path: Option<&Path>,
    bytes: &[u8],
    readings: &[Reading],
) -> Result<usize, TestCaseError> {
    let file = || SourceFile::from_bytes("scene.ray", path.map(Path::to_path_buf), bytes.to_vec());
    let options = Options::default();
    let mut db = SourceDb::new();
    let root = db.add(file());
    let pre = preprocess(&mut db, root, &options, &DiskLoader);
    let whole = parse(&pre, &db, root);
    let mut taken = 0;
    for reading in readings {
        let reading = *reading;
        let in_batches = parse_in_batches(&pre, &db, root, &reading);
        prop_assert!(in_batches.file == whole.file, "{:?}", reading);
        let is_cut = !reading.split_points(&db.get(root).text).is_empty();
        for read_ahead in [false, true].into_iter().filter(|&r| !r || is_cut) {
            let mut db = SourceDb::new();
            let root = db.add(file());
            let tree = RefCell::new(TreeBuilder::default());
            let read_ahead_db = db.clone();
            let mut here = ReadHere::new(&read_ahead_db, root, reading, &tree);
            let mut source = TokenSource::new(&mut db, root, &options, &DiskLoader);
            let ahead: &mut dyn ReadAhead = if read_ahead {
                &mut here
            } else {
                &mut NothingAhead
            };
            let diagnostics =
                parse_pieces_in_batches(&mut source, root, &reading, ahead, &mut |piece| {
                    tree.borrow_mut().push(piece)
                });
            taken += here.taken;
            drop(here);
            prop_assert_eq!(&diagnostics, &in_batches.diagnostics, "{:?}", reading);
            prop_assert!(tree.into_inner().finish() == whole.file, "{:?}", reading);
            prop_assert!(source.pending().is_empty(), "{:?}", reading);
        }
    }
    Ok(taken)
}

/// Reads each segment when it is asked for, on this thread: the reading
/// made ahead, on either thread of a check, without the threads.
pub struct ReadHere<'t> {
    segments: SegmentReader<'t>,
    pieces: Vec<Piece>,
    tree: &'t RefCell<TreeBuilder>,
    /// How many segments were handed over.
    pub taken: usize,
}

impl<'t> ReadHere<'t> {
    pub fn new(
        db: &'t SourceDb,
        root: FileId,
        reading: Reading,
        tree: &'t RefCell<TreeBuilder>,
    ) -> Self {
        ReadHere {
            segments: SegmentReader::new(db, root, reading),
            pieces: Vec::new(),
            tree,
            taken: 0,
        }
    }
}

impl ReadAhead for ReadHere<'_> {
    fn ready(&mut self, index: usize) -> Option<ReadSegment> {
        self.pieces.clear();
        let pieces = &mut self.pieces;
        self.segments.read(index, &mut |piece| pieces.push(piece))
    }

    fn hand_over(&mut self) {
        self.taken += 1;
        for piece in self.pieces.drain(..) {
            self.tree.borrow_mut().push(piece);
        }
    }
}
