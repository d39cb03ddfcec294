//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::collections::HashMap;
use std::io;
use std::path::{Path, PathBuf};

use raykit_preprocessor::{preprocess, FileLoader, Options, Preprocessed};
use raykit_span::{SourceDb, SourceFile};

/// Files held in memory, by path.
#[derive(Default)]
pub struct MemoryLoader {
    pub files: HashMap<PathBuf, Vec<u8>>,
}

impl MemoryLoader {
    pub fn with(mut self, path: &str, text: &str) -> Self {
        self.files
            .insert(PathBuf::from(path), text.as_bytes().to_vec());
        self
    }
}

impl FileLoader for MemoryLoader {
    fn load(&self, path: &Path) -> io::Result<Vec<u8>> {
        self.files
            .get(path)
            .cloned()
            .ok_or_else(|| io::Error::from(io::ErrorKind::NotFound))
    }
}

pub struct Run {
    pub db: SourceDb,
    pub pre: Preprocessed,
}

impl Run {
    /// The output as text, one space between tokens.
    pub fn text(&self) -> String {
        self.pre
            .tokens
            .iter()
            .map(|t| self.db.text(t.span))
            .collect::<Vec<_>>()
            .join(" ")
    }

    pub fn codes(&self) -> Vec<&'static str> {
        self.pre.diagnostics.iter().map(|d| d.code).collect()
    }

    pub fn error_codes(&self) -> Vec<&'static str> {
        self.pre
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code)
            .collect()
    }

    pub fn diagnostic(&self, code: &str) -> &raykit_diagnostics::Diagnostic {
        self.pre
            .diagnostics
            .iter()
            .find(|d| d.code == code)
            .unwrap_or_else(|| panic!("no `{code}` diagnostic in {:#?}", self.pre.diagnostics))
    }

    pub fn assert_clean(&self) {
        assert!(
            self.pre.diagnostics.is_empty(),
            "{:#?}",
            self.pre.diagnostics
        );
    }

    /// Every span the preprocessor hands out lies inside its file.
    pub fn assert_spans_valid(&self) {
        let valid = |span: raykit_span::Span| {
            (span.file.0 as usize) < self.db.len()
                && span.start <= span.end
                && self.db.get(span.file).text.get(span.range()).is_some()
        };
        for d in &self.pre.diagnostics {
            assert!(valid(d.span), "{d:?}");
            for label in &d.related {
                assert!(valid(label.span), "{d:?}");
            }
        }
        for t in &self.pre.tokens {
            assert!(valid(t.span), "{t:?}");
            assert!(valid(self.pre.site(t)), "{t:?}");
        }
        for e in &self.pre.expansions {
            assert!(valid(e.site) && valid(e.definition), "{e:?}");
        }
        for m in &self.pre.macros {
            assert!(valid(m.name_span) && valid(m.directive), "{m:?}");
        }
        for i in &self.pre.includes {
            assert!(valid(i.directive) && valid(i.path_span), "{i:?}");
        }
    }
}

pub fn run_with(text: &str, options: &Options, loader: &dyn FileLoader) -> Run {
    run_file("scene.ray", None, text, options, loader)
}

pub fn run_file(
    name: &str,
    path: Option<PathBuf>,
    text: &str,
    options: &Options,
    loader: &dyn FileLoader,
) -> Run {
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_text(name, path, text));
    let pre = preprocess(&mut db, root, options, loader);
    let run = Run { db, pre };
    run.assert_spans_valid();
    run
}

pub fn run(text: &str) -> Run {
    run_with(text, &Options::default(), &MemoryLoader::default())
}

/// The output text of `text`, asserting that it preprocesses cleanly.
pub fn clean(text: &str) -> String {
    let run = run(text);
    run.assert_clean();
    run.text()
}
