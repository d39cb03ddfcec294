//! Parses scene text through the real preprocessor.
#![allow(dead_code)]

use std::path::Path;

use proptest::prelude::*;
use raykit_parser::{ast, parse, parse_in_batches, parse_pieces_in_batches, Parse, TreeBuilder};
use raykit_preprocessor::{preprocess, DiskLoader, Options, TokenSource};
use raykit_span::{SourceDb, SourceFile};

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

/// Parses `bytes` whole, then in batches of each of `batches` tokens, both
/// from preprocessed tokens and straight from a [`TokenSource`]; fails
/// unless every batched reading builds the tree of the whole parse, and
/// the two readings in equal batches report the same errors and leave no
/// token unread.
pub fn check_batches(
    path: Option<&Path>,
    bytes: &[u8],
    batches: &[usize],
) -> Result<(), TestCaseError> {
    let file = || SourceFile::from_bytes("scene.ray", path.map(Path::to_path_buf), bytes.to_vec());
    let options = Options::default();
    let mut db = SourceDb::new();
    let root = db.add(file());
    let pre = preprocess(&mut db, root, &options, &DiskLoader);
    let whole = parse(&pre, &db, root);
    for &batch in batches {
        let in_batches = parse_in_batches(&pre, &db, root, batch);
        prop_assert!(in_batches.file == whole.file, "batches of {}", batch);
        let mut db = SourceDb::new();
        let root = db.add(file());
        let mut source = TokenSource::new(&mut db, root, &options, &DiskLoader);
        let mut tree = TreeBuilder::default();
        let diagnostics =
            parse_pieces_in_batches(&mut source, root, batch, &mut |piece| tree.push(piece));
        prop_assert_eq!(
            &diagnostics,
            &in_batches.diagnostics,
            "batches of {}",
            batch
        );
        prop_assert!(tree.finish() == whole.file, "batches of {}", batch);
        prop_assert!(source.pending().is_empty(), "batches of {}", batch);
    }
    Ok(())
}
