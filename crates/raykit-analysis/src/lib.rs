//! One call from a scene's text to everything raykit knows about it. The
//! CLI and the language server both stand on [`analyze`]; neither runs the
//! stages itself.

#[cfg(feature = "read-ahead")]
mod read_ahead;

/// Without the `read-ahead` feature a large check reads on one thread.
#[cfg(not(feature = "read-ahead"))]
mod read_ahead {
    use std::cell::RefCell;

    use raykit_parser::{NothingAhead, ReadAhead, Reading};
    use raykit_scene::SceneBuilder;
    use raykit_span::{FileId, SourceDb};

    pub(crate) fn with_second_thread<R>(
        _db: &SourceDb,
        _root: FileId,
        _reading: &Reading,
        _builder: &RefCell<SceneBuilder>,
        read: impl FnOnce(&mut dyn ReadAhead) -> R,
    ) -> R {
        read(&mut NothingAhead)
    }
}

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use raykit_diagnostics::Diagnostic;
use raykit_parser::{ast, Parse, Reading};
use raykit_preprocessor::{FileLoader, Preprocessed, TokenSource};
use raykit_scene::{BuildOptions, SceneBuild, SceneBuilder};
use raykit_span::{FileBytes, FileId, SourceDb, SourceFile};

pub use raykit_preprocessor::{DiskLoader, Limits, Options as PreprocessOptions};

#[derive(Clone, Debug)]
pub struct AnalysisOptions {
    pub preprocess: PreprocessOptions,
    pub build: BuildOptions,
    /// Keep the preprocessed tokens and the syntax tree. The language
    /// server needs them; a one-shot check reads the file batch by batch
    /// and builds the scene piece by piece instead, holding neither whole,
    /// which keeps its memory near the scene's own (and it records only
    /// the uses of names the linter reads: see
    /// [`BuildOptions::record_every_use`]).
    pub keep_syntax: bool,
    /// How the parser batches tokens and cuts a large file into segments,
    /// which a one-shot check shares out between two threads.
    pub reading: Reading,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            preprocess: PreprocessOptions::default(),
            build: BuildOptions::default(),
            keep_syntax: true,
            reading: Reading::DEFAULT,
        }
    }
}

/// Every stage's output for one root file.
#[derive(Debug)]
pub struct Analysis {
    pub db: SourceDb,
    pub root: FileId,
    /// Without [`AnalysisOptions::keep_syntax`], no tokens.
    pub preprocessed: Preprocessed,
    /// Without [`AnalysisOptions::keep_syntax`], the syntax errors only.
    pub parse: Parse,
    pub scene: SceneBuild,
}

impl Analysis {
    /// All diagnostics of all stages, in file and position order.
    pub fn diagnostics(&self) -> Vec<&Diagnostic> {
        let mut all: Vec<&Diagnostic> = self
            .preprocessed
            .diagnostics
            .iter()
            .chain(&self.parse.diagnostics)
            .chain(&self.scene.diagnostics)
            .collect();
        all.sort_by_key(|d| (d.span.file != self.root, d.span.file, d.span.start));
        all
    }

    pub fn error_count(&self) -> usize {
        self.diagnostics().iter().filter(|d| d.is_error()).count()
    }
}

/// Analyses a scene whose text is already in hand (a buffer, stdin).
/// `path` places it in the file system so that includes resolve.
pub fn analyze(
    name: &str,
    path: Option<PathBuf>,
    bytes: impl Into<FileBytes>,
    options: &AnalysisOptions,
    loader: &dyn FileLoader,
) -> Analysis {
    let never = || false;
    analyze_unless(name, path, bytes, options, loader, &never)
        .expect("an analysis that is never cancelled finishes")
}

/// As [`analyze`], but gives up (returning `None`) when `cancelled` says so
/// between stages: the language server's answer to an edit that makes a
/// running analysis of a large scene stale.
pub fn analyze_unless(
    name: &str,
    path: Option<PathBuf>,
    bytes: impl Into<FileBytes>,
    options: &AnalysisOptions,
    loader: &dyn FileLoader,
    cancelled: &dyn Fn() -> bool,
) -> Option<Analysis> {
    let mut db = SourceDb::new();
    let bytes = bytes.into();
    let text_bytes = bytes.as_slice().len();
    let root = db.add(SourceFile::from_bytes(name, path, bytes));
    let (mut preprocessed, parse, scene) = if options.keep_syntax {
        let preprocessed =
            raykit_preprocessor::preprocess(&mut db, root, &options.preprocess, loader);
        if cancelled() {
            return None;
        }
        let parse = raykit_parser::parse_in_batches(&preprocessed, &db, root, &options.reading);
        if cancelled() {
            return None;
        }
        let scene = raykit_scene::build(&parse.file, &options.build);
        (preprocessed, parse, scene)
    } else {
        // The second thread reads the root as it is now: preprocessing
        // may add files, never change this one.
        let read_ahead_db = db.clone();
        let mut source = TokenSource::new(&mut db, root, &options.preprocess, loader);
        // Nothing navigates a one-shot check's scene.
        let build = BuildOptions {
            record_every_use: false,
            ..options.build
        };
        let builder = RefCell::new(SceneBuilder::new(&build));
        builder.borrow_mut().make_room_for(text_bytes);
        let reading = &options.reading;
        let diagnostics =
            read_ahead::with_second_thread(&read_ahead_db, root, reading, &builder, |ahead| {
                raykit_parser::parse_pieces_in_batches(
                    &mut source,
                    root,
                    reading,
                    ahead,
                    &mut |piece| builder.borrow_mut().push(&piece),
                )
            });
        let builder = builder.into_inner();
        let parse = Parse {
            file: ast::File::default(),
            diagnostics,
        };
        (source.finish(), parse, builder.finish())
    };
    for diagnostic in &mut preprocessed.diagnostics {
        if let Some(key) = limit_key(diagnostic.code) {
            let note = format!("the limit is `limits.{key}` in raykit.toml");
            diagnostic.notes.push(note);
        }
    }
    Some(Analysis {
        db,
        root,
        preprocessed,
        parse,
        scene,
    })
}

/// The `raykit.toml` key (in `[limits]`) that sets the limit a
/// preprocessor error reports, so that the error says how to raise it.
fn limit_key(code: &str) -> Option<&'static str> {
    match code {
        "include-depth" => Some("include-depth"),
        "expansion-limit" => Some("expansion-tokens"),
        "file-too-large" => Some("file-size"),
        _ => None,
    }
}

/// Reads `path` and analyses it.
/// Every file the scene at `path` includes, directly or through another,
/// as its analysis finds them (canonical paths); none when it cannot be
/// read.
pub fn included_files(
    path: &Path,
    options: &PreprocessOptions,
    loader: &dyn FileLoader,
) -> Vec<PathBuf> {
    let Ok(bytes) = std::fs::read(path) else {
        return Vec::new();
    };
    let mut db = SourceDb::new();
    let name = path.display().to_string();
    let root = db.add(SourceFile::from_bytes(
        name,
        Some(path.to_path_buf()),
        bytes,
    ));
    let preprocessed = raykit_preprocessor::preprocess(&mut db, root, options, loader);
    preprocessed
        .includes
        .iter()
        .filter_map(|include| db.get(include.resolved?).path.as_ref()?.canonicalize().ok())
        .collect()
}

pub fn analyze_path(path: &Path, options: &AnalysisOptions) -> std::io::Result<Analysis> {
    let loader = DiskLoader;
    let bytes = loader.load(path)?;
    Ok(analyze(
        &path.display().to_string(),
        Some(path.to_path_buf()),
        bytes,
        options,
        &loader,
    ))
}
