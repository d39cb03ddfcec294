//! The stages before the scene, run the way `raykit-analysis` runs them
//! (which the scene crate cannot depend on).

use std::path::PathBuf;

use raykit_parser::Parse;
use raykit_preprocessor::Preprocessed;
use raykit_span::{SourceDb, SourceFile};

/// Preprocesses and parses `bytes`; `path` places the file so that its
/// includes resolve.
pub fn parse(name: &str, path: Option<PathBuf>, bytes: Vec<u8>) -> (Preprocessed, Parse) {
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_bytes(name, path, bytes));
    let preprocessed = raykit_preprocessor::preprocess(
        &mut db,
        root,
        &Default::default(),
        &raykit_preprocessor::DiskLoader,
    );
    let parse = raykit_parser::parse(&preprocessed, &db, root);
    (preprocessed, parse)
}
