//! The lexer and the preprocessor on arbitrary bytes: the lexer's view is
//! lossless, every output token points into its file, and every diagnostic
//! is sound. Includes read the input again ([`raykit_fuzz::EchoLoader`]).
#![no_main]

use libfuzzer_sys::fuzz_target;
use raykit_span::{SourceDb, SourceFile};

fuzz_target!(|bytes: &[u8]| {
    let file = SourceFile::from_bytes("input.ray", Some(raykit_fuzz::input_path()), bytes.to_vec());
    assert_eq!(
        file.original_bytes(),
        bytes,
        "the original bytes are not restored"
    );
    raykit_fuzz::assert_lossless(&file.text);
    let mut db = SourceDb::new();
    let root = db.add(file);
    let preprocessed = raykit_preprocessor::preprocess(
        &mut db,
        root,
        &raykit_fuzz::preprocess_options(),
        &raykit_fuzz::EchoLoader(bytes),
    );
    for token in &preprocessed.tokens {
        for span in [token.span, preprocessed.site(token)] {
            let text = &db.get(span.file).text;
            assert!(
                text.get(span.range()).is_some(),
                "{token:?} points outside its file"
            );
        }
    }
    raykit_fuzz::assert_diagnostics_sound(&db, &preprocessed.diagnostics);
});
