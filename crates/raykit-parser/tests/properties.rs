//! Arbitrary bytes and token soups never panic, never hang, and every
//! reported span lies inside the input; read in batches of any size, soups
//! give the tree and the errors of a whole parse.

mod common;

use proptest::prelude::*;
use raykit_parser::parse;
use raykit_preprocessor::{preprocess, DiskLoader, Options};
use raykit_span::{SourceDb, SourceFile};

fn check_spans(bytes: Vec<u8>) -> Result<(), TestCaseError> {
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_bytes("soup.ray", None, bytes));
    let pre = preprocess(&mut db, root, &Options::default(), &DiskLoader);
    let parsed = parse(&pre, &db, root);
    for diagnostic in pre.diagnostics.iter().chain(&parsed.diagnostics) {
        let file = db.get(diagnostic.span.file);
        prop_assert!(diagnostic.span.start <= diagnostic.span.end);
        prop_assert!(
            diagnostic.span.end as usize <= file.text.len(),
            "{diagnostic:?}"
        );
    }
    Ok(())
}

const WORDS: &[&str] = &[
    "sphere",
    "box",
    "list",
    "grid",
    "end",
    "union",
    "difference",
    "surface",
    "applysurf",
    "cursurf",
    "name",
    "object",
    "light",
    "point",
    "spot",
    "ambient",
    "diffuse",
    "texture",
    "checker",
    "image",
    "map",
    "planar",
    "translate",
    "rotate",
    "transform",
    "eyep",
    "fov",
    "screen",
    "define",
    "print",
    "atmosphere",
    "fog",
    "1",
    "-",
    "+",
    "2.5",
    ".5",
    "1e3",
    "(",
    ")",
    ",",
    "*",
    "/",
    "^",
    "%",
    "x",
    "a-b",
    "red",
    "sin",
    "linear",
    "/*",
    "*/",
    "\n",
    "#define X(a) a a",
    "#if 1",
    "#endif",
    "X(1)",
    "a/b",
    "@",
    "\u{e9}",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check_spans(bytes)?;
    }

    #[test]
    fn token_soup(words in proptest::collection::vec(proptest::sample::select(WORDS), 0..120)) {
        check_spans(words.join(" ").into_bytes())?;
    }

    #[test]
    fn token_soups_read_the_same_in_batches(
        words in proptest::collection::vec(proptest::sample::select(WORDS), 0..120),
        batch in 1usize..40,
        unit in 1usize..40,
    ) {
        let readings = [common::in_batches(&[batch]), common::cut(unit, &[batch])].concat();
        common::check_readings(None, words.join(" ").as_bytes(), &readings)?;
    }
}
