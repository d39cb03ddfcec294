//! Parses scene text through the real preprocessor.

use raykit_parser::{ast, parse, Parse};
use raykit_preprocessor::{preprocess, DiskLoader, Options};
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
