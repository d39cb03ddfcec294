//! What the fuzz targets share: a loader that never touches the disk,
//! limits small enough that one input costs milliseconds, and the checks
//! that every stage's output must pass whatever the input.

use std::io;
use std::path::{Path, PathBuf};

use raykit_diagnostics::{Diagnostic, Renderer};
use raykit_lexer::TokenKind;
use raykit_preprocessor::{FileLoader, Limits, Options};
use raykit_span::SourceDb;

/// Where the fuzzed file pretends to live, so that includes resolve.
pub fn input_path() -> PathBuf {
    PathBuf::from("/fuzz/input.ray")
}

/// Answers every `#include` with the fuzzed bytes themselves: an input
/// that includes anything includes itself, which drives the include
/// cycle, depth and guard logic without reading a file.
pub struct EchoLoader<'a>(pub &'a [u8]);

impl FileLoader for EchoLoader<'_> {
    fn load(&self, _path: &Path) -> io::Result<Vec<u8>> {
        Ok(self.0.to_vec())
    }

    fn file_size(&self, _path: &Path) -> Option<u64> {
        Some(self.0.len() as u64)
    }
}

/// The default options with the expansion budget and include depth cut
/// down: the defaults are reached only after seconds of honest work (an
/// input that includes itself twice makes 2^64 files under the default
/// depth, since every include echoes it), which would read as a hang to
/// the fuzzer; the limit logic is the same at any size.
pub fn preprocess_options() -> Options {
    Options {
        limits: Limits {
            max_expanded_tokens: 100_000,
            max_include_depth: 8,
            ..Limits::default()
        },
        ..Options::default()
    }
}

/// Every byte of `text` lies in exactly one token, in order.
pub fn assert_lossless(text: &str) {
    let mut expected_start = 0;
    for token in raykit_lexer::lex(text, 0) {
        assert_eq!(
            token.start, expected_start,
            "a gap or overlap before {token:?}"
        );
        assert!(token.len > 0, "an empty token {token:?}");
        assert!(
            text.is_char_boundary(token.range().end),
            "{token:?} splits a character"
        );
        expected_start = token.end();
    }
    assert_eq!(
        expected_start as usize,
        text.len(),
        "the tokens stop short of the end"
    );
}

/// The significant tokens of `text`, kind and spelling: what formatting
/// must not change.
pub fn significant_tokens(text: &str) -> Vec<(TokenKind, &str)> {
    raykit_lexer::lex(text, 0)
        .filter(|token| !token.kind.is_trivia())
        .map(|token| (token.kind, &text[token.range()]))
        .collect()
}

/// Every span of every diagnostic lies inside its file, on character
/// boundaries, and every diagnostic renders for the terminal with no
/// control character but line breaks.
pub fn assert_diagnostics_sound<'a>(
    db: &SourceDb,
    diagnostics: impl IntoIterator<Item = &'a Diagnostic>,
) {
    let mut renderer = Renderer::new(db, false);
    for diagnostic in diagnostics {
        let spans =
            std::iter::once(diagnostic.span).chain(diagnostic.related.iter().map(|l| l.span));
        for span in spans {
            assert!(
                (span.file.0 as usize) < db.len(),
                "{diagnostic:?} names no file"
            );
            let text = &db.get(span.file).text;
            assert!(span.start <= span.end, "{diagnostic:?} has a reversed span");
            assert!(
                text.get(span.range()).is_some(),
                "{diagnostic:?} is outside its file or splits a character"
            );
        }
        assert!(
            !diagnostic.message.is_empty(),
            "{diagnostic:?} says nothing"
        );
        let report = renderer.render(diagnostic);
        assert!(
            report.starts_with(&format!("[{}] ", diagnostic.code)),
            "{diagnostic:?} rendered as {report}"
        );
        let control = report.chars().find(|&c| c.is_control() && c != '\n');
        assert_eq!(
            control, None,
            "{diagnostic:?} sends a control character to the terminal: {report}"
        );
    }
}
