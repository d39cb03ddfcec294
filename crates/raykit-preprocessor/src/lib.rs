//! The built-in C preprocessor. Rayshade pipes every scene through cpp
//! before its own parser sees it; [`preprocess`] does the same work without
//! an external cpp: it follows `#include`s, expands macros, evaluates the
//! `#if` family and hands back the significant tokens rayshade's parser
//! would see, each mapped to where its characters are written and to the
//! macro expansion that produced it.
//!
//! Tokens in scene text are the rayshade lexer's ([`raykit_lexer::lex`]);
//! directive lines are read with C's rules (identifiers, integer literals,
//! `==`, `"file"`, ...), since that is the language cpp speaks there. A
//! macro is therefore used only where a whole rayshade name (or keyword)
//! spells it: `R` in `R-1` is not replaced, since rayshade reads `R-1` as
//! one name. Stray characters are reported here and left out of the output.
//!
//! Diagnostic codes. Errors: `unterminated-comment`, `invalid-character`,
//! `stray-hash`, `unknown-directive`, `bad-directive`, `bad-define`,
//! `unsupported-macro` (`#`, `##`), `macro-arguments`,
//! `unterminated-macro-call`, `bad-condition`, `division-by-zero`,
//! `unmatched-conditional`, `else-after-else`, `unterminated-conditional`,
//! `error-directive`, `include-syntax`, `include-not-found`,
//! `include-unreadable`, `include-cycle`, `include-depth`, `file-too-large`,
//! `expansion-depth`, `expansion-limit`. Warnings: `invalid-utf8`,
//! `macro-redefined`, `extra-tokens`, `warning-directive`.

mod condition;
mod directive;
mod expand;
mod files;
mod macros;
mod scan;

use std::io::{self, Read};
use std::path::{Path, PathBuf};

use raykit_diagnostics::Diagnostic;
pub use raykit_lexer::TokenKind;
use raykit_span::{FileId, SourceDb, SourceFile, SourceText, Span};
use rustc_hash::FxHashMap;

use expand::{Context, Item, Mode};
use files::{FileFrame, Lexeme};
use macros::MacroTable;

/// A significant token after preprocessing. Its text is `db.text(tok.span)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PpToken {
    pub kind: TokenKind,
    /// Where the token's characters are written: in a file as read, inside a
    /// `#define` body, in a macro argument at the use site, or in the
    /// synthetic `<command line>` file for `-D` macros.
    pub span: Span,
    /// The macro expansion that produced this token, or [`ExpansionId::NONE`].
    pub expansion: ExpansionId,
}

impl PpToken {
    /// Whether the token is written in `file` itself, not made by a macro.
    pub fn is_written_in(&self, file: FileId) -> bool {
        self.span.file == file && self.expansion.is_none()
    }
}

/// Index into [`Preprocessed::expansions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ExpansionId(pub u32);

impl ExpansionId {
    pub const NONE: ExpansionId = ExpansionId(u32::MAX);

    pub fn is_none(self) -> bool {
        self == Self::NONE
    }

    fn index(self) -> Option<usize> {
        (!self.is_none()).then_some(self.0 as usize)
    }
}

/// One use of a macro.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Expansion {
    pub macro_name: String,
    /// The whole use, e.g. `EXPAND(0.7)`; for a use inside another macro's
    /// body, the use as written there.
    pub site: Span,
    /// The macro's name in its `#define`.
    pub definition: Span,
    /// The expansion whose output held this use; NONE for written text.
    pub parent: ExpansionId,
}

/// One `#define`, or one `-D` option.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MacroDef {
    pub name: String,
    pub name_span: Span,
    /// The parameter names of a function-like macro; None for object-like.
    pub params: Option<Vec<String>>,
    /// The whole directive line.
    pub directive: Span,
}

/// One `#include` directive that was obeyed (not skipped).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Include {
    /// The whole `#include` line.
    pub directive: Span,
    /// The file name as written, without its quotes or angle brackets.
    pub path_span: Span,
    pub requested: String,
    /// The file read; None when it was not found, could not be read, or
    /// was refused (an include cycle, a limit).
    pub resolved: Option<FileId>,
}

/// `diagnostic`, in an included file, with the way it was included:
/// "included here" at the innermost `#include` line of `chain` and a note
/// `included from FILE:LINE` for each.
pub fn with_include_chain(db: &SourceDb, mut diagnostic: Diagnostic, chain: &[Span]) -> Diagnostic {
    if let Some(&innermost) = chain.first() {
        diagnostic = diagnostic.with_related(innermost, "included here");
    }
    for directive in chain {
        let file = db.get(directive.file);
        let line = file.line_col(directive.start).line + 1;
        diagnostic
            .notes
            .push(format!("included from {}:{line}", file.name));
    }
    diagnostic
}

/// What rayshade's parser would see, and how it got there.
#[derive(Clone, Debug, Default)]
pub struct Preprocessed {
    /// The file that was preprocessed.
    pub root: FileId,
    pub tokens: Vec<PpToken>,
    pub expansions: Vec<Expansion>,
    pub includes: Vec<Include>,
    /// Every `#define` seen (and every `-D`), in order.
    pub macros: Vec<MacroDef>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Preprocessed {
    /// Where the user sees a token: its own span for written tokens; for
    /// macro output, the site of the outermost expansion.
    #[inline]
    pub fn site(&self, token: &PpToken) -> Span {
        // Nearly every token is written text: skip the chain walk.
        if token.expansion.is_none() {
            return token.span;
        }
        self.expansion_site(token)
    }

    #[inline(never)]
    fn expansion_site(&self, token: &PpToken) -> Span {
        self.expansion_chain(token.expansion)
            .last()
            .map_or(token.span, |outermost| outermost.site)
    }

    /// The `#include` lines that lead from the root to `file`, innermost
    /// first, each file placed by its first include.
    pub fn include_chain(&self, file: FileId) -> Vec<Span> {
        let mut chain = Vec::new();
        let mut current = file;
        // Each step goes to a file included earlier, so the chain is at
        // most as long as the includes; the bound keeps a hand-made loop
        // from going round.
        while current != self.root && chain.len() < self.includes.len() {
            let Some(include) = self.includes.iter().find(|i| i.resolved == Some(current)) else {
                break;
            };
            chain.push(include.directive);
            current = include.directive.file;
        }
        chain
    }

    /// The chain of expansions from innermost to outermost.
    pub fn expansion_chain(&self, id: ExpansionId) -> impl Iterator<Item = &Expansion> {
        let mut next = id.index();
        std::iter::from_fn(move || {
            let index = next?;
            let expansion = self.expansions.get(index)?;
            // A parent is always recorded before its children, so the chain
            // only walks backwards; anything else would be a hand-made loop.
            next = expansion.parent.index().filter(|&parent| parent < index);
            Some(expansion)
        })
    }

    pub fn expansion(&self, id: ExpansionId) -> Option<&Expansion> {
        self.expansions.get(id.index()?)
    }

    /// The include directive that pulled `file` in (None for the root).
    pub fn included_from(&self, file: FileId) -> Option<&Include> {
        self.includes
            .iter()
            .find(|include| include.resolved == Some(file))
    }

    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Reads the files that `#include` names. The language server supplies one
/// that prefers unsaved editor buffers to the disk.
pub trait FileLoader {
    fn load(&self, path: &Path) -> io::Result<Vec<u8>>;

    /// As [`FileLoader::load`], reading no more than `limit + 1` bytes:
    /// enough to tell that a file is over the limit without reading it
    /// whole, for a file whose size cannot be known first (one that grows
    /// while it is read).
    fn load_at_most(&self, path: &Path, _limit: u64) -> io::Result<Vec<u8>> {
        self.load(path)
    }

    /// The file's size if it can be known without reading it, so that an
    /// oversized file is refused before it is read.
    fn file_size(&self, _path: &Path) -> Option<u64> {
        None
    }
}

/// Reads files from the file system.
#[derive(Clone, Copy, Debug, Default)]
pub struct DiskLoader;

impl FileLoader for DiskLoader {
    fn load(&self, path: &Path) -> io::Result<Vec<u8>> {
        self.load_at_most(path, u64::MAX)
    }

    /// Reads only regular files: a device such as `/dev/zero` or
    /// `/dev/stdin`, a pipe or a folder would never end, block or fail
    /// late, and is refused before it is opened (a pipe's `open` itself
    /// waits for a writer).
    fn load_at_most(&self, path: &Path, limit: u64) -> io::Result<Vec<u8>> {
        let not_regular = || {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                "it is not a regular file (a device, a pipe or a folder)",
            )
        };
        if !std::fs::metadata(path)?.is_file() {
            return Err(not_regular());
        }
        let file = std::fs::File::open(path)?;
        let metadata = file.metadata()?;
        if !metadata.is_file() {
            return Err(not_regular());
        }
        // The size is only a hint (a sparse file may claim terabytes).
        let mut bytes = Vec::with_capacity(metadata.len().min(limit).min(1 << 26) as usize);
        file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
        Ok(bytes)
    }

    fn file_size(&self, path: &Path) -> Option<u64> {
        std::fs::metadata(path).ok().map(|metadata| metadata.len())
    }
}

/// Reads no file: for text taken on its own (a formatter's input, an
/// expression under the cursor), where an `#include` cannot be followed.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoFiles;

impl FileLoader for NoFiles {
    fn load(&self, path: &Path) -> io::Result<Vec<u8>> {
        Err(io::Error::new(
            io::ErrorKind::NotFound,
            format!("{} is not read: the text stands on its own", path.display()),
        ))
    }
}

/// Bounds that keep hostile or broken input from hanging the preprocessor
/// or exhausting memory. Each one, when hit, is an error that names it.
/// Users set them in the `[limits]` table of `raykit.toml` (the key of
/// each is given below; raykit-config reads them).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// How deep `#include`s nest; `include-depth`.
    pub max_include_depth: usize,
    /// Total output tokens; macro substitution work is held to the same
    /// number separately. `expansion-tokens`.
    pub max_expanded_tokens: usize,
    /// Macro expansions nested inside one another (this also bounds the
    /// preprocessor's own recursion, so keep it in the hundreds). Not a
    /// user setting, for that reason.
    pub max_expansion_depth: usize,
    /// The largest file read, in bytes (never more than 4 GiB, as spans
    /// are 32-bit); `file-size`.
    pub max_file_size: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_include_depth: 64,
            max_expanded_tokens: 50_000_000,
            max_expansion_depth: 256,
            max_file_size: 256 * 1024 * 1024,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// `-D NAME[=VALUE]`; no value means 1. NAME may be `F(x)` for a
    /// function-like macro, as with cpp.
    pub defines: Vec<(String, Option<String>)>,
    /// `-I` directories, searched in order.
    pub include_dirs: Vec<PathBuf>,
    pub limits: Limits,
}

/// Preprocesses `root` (already in `db`). Included files and the
/// `<command line>` file of `-D` macros are added to `db`.
pub fn preprocess(
    db: &mut SourceDb,
    root: FileId,
    options: &Options,
    loader: &dyn FileLoader,
) -> Preprocessed {
    let mut source = TokenSource::new(db, root, options, loader);
    source.fill(usize::MAX);
    source.finish()
}

/// The preprocessed tokens of a file, made as they are asked for, so that
/// a reader that is done with the first tokens can let them go: a large
/// scene need never be held whole as tokens.
pub struct TokenSource<'a> {
    preprocessor: Preprocessor<'a>,
    /// Whether the root was accepted and tokens may still come.
    running: bool,
}

impl<'a> TokenSource<'a> {
    pub fn new(
        db: &'a mut SourceDb,
        root: FileId,
        options: &'a Options,
        loader: &'a dyn FileLoader,
    ) -> Self {
        let mut preprocessor = Preprocessor::new(db, options, loader);
        let running = preprocessor.start(root);
        TokenSource {
            preprocessor,
            running,
        }
    }

    /// Preprocesses until at least `count` tokens wait in
    /// [`TokenSource::pending`] or the input ends; false once every token
    /// has been made.
    pub fn fill(&mut self, count: usize) -> bool {
        self.fill_to(count, u32::MAX)
    }

    /// As [`TokenSource::fill`], stopping early once a token written in the
    /// root file after offset `past` is pending: a reader that ends its
    /// batch at `past` needs nothing beyond.
    pub fn fill_to(&mut self, count: usize, past: u32) -> bool {
        // Room for all of them at once: a vector that grows by doubling
        // writes each size into fresh memory and may end with twice the
        // room it needs. When `count` is "all", room for a token per two
        // bytes of the root: dense numeric scenes run four bytes a token,
        // and capacity that is never written is not resident.
        let tokens = &mut self.preprocessor.out.tokens;
        let root_bytes = self
            .preprocessor
            .db
            .get(self.preprocessor.out.root)
            .text
            .len();
        tokens.reserve(count.min(root_bytes / 2).saturating_sub(tokens.len()));
        self.running = self.running && self.preprocessor.run_until(count, past);
        self.running
    }

    /// The tokens made and not yet released, in order.
    pub fn pending(&self) -> &[PpToken] {
        &self.preprocessor.out.tokens
    }

    /// Lets the first `count` pending tokens go.
    pub fn release(&mut self, count: usize) {
        let preprocessor = &mut self.preprocessor;
        preprocessor.out.tokens.drain(..count);
        preprocessor.released += count;
    }

    /// Whether preprocessing the root's text from here on makes the plain
    /// tokens of the text, as long as the text holds no directive, stray
    /// character or unterminated comment: the root is the only file being
    /// read, outside any `#if` group, and no macro is defined or being
    /// expanded.
    pub fn is_plain(&self) -> bool {
        let preprocessor = &self.preprocessor;
        let root = preprocessor.out.root;
        self.running
            && !preprocessor.stopped
            && preprocessor.frames.len() == 1
            && preprocessor.frames[0].file == root
            && preprocessor.frames[0].conditionals.is_empty()
            && preprocessor.macros.is_empty()
            && preprocessor.contexts.is_empty()
            && preprocessor.pushback.is_none()
            && preprocessor.isolation == 0
            && preprocessor
                .out
                .tokens
                .iter()
                .all(|t| t.is_written_in(root))
    }

    /// Goes on at `to` (a byte offset in the root file, where a token
    /// starts, the first on its line) as if the root's text up to it had
    /// been preprocessed and its `tokens` tokens released: for a reader
    /// that read that text elsewhere, as plain tokens. Does it, and says
    /// true, only when that is what preprocessing here would have made:
    /// [`TokenSource::is_plain`], and the token limit leaves room. That the
    /// text holds no directive, stray character or unterminated comment
    /// is the other reader's to check. Pending tokens before `to` are
    /// dropped.
    pub fn skip_plain(&mut self, to: u32, tokens: usize) -> bool {
        if !self.is_plain() {
            return false;
        }
        let preprocessor = &mut self.preprocessor;
        let skipped = preprocessor
            .out
            .tokens
            .partition_point(|t| t.span.start < to);
        let made = preprocessor.released + tokens + preprocessor.out.tokens.len() - skipped;
        if made > preprocessor.options.limits.max_expanded_tokens {
            return false;
        }
        preprocessor.out.tokens.drain(..skipped);
        preprocessor.released += tokens;
        let frame = &mut preprocessor.frames[0];
        frame.seen_anything = true;
        if preprocessor.out.tokens.is_empty() {
            let waiting = &preprocessor.batch[preprocessor.batch_pos..];
            match waiting.iter().position(|lexeme| lexeme.start >= to) {
                Some(first_kept) => preprocessor.batch_pos += first_kept,
                None => {
                    preprocessor.batch.clear();
                    preprocessor.batch_pos = 0;
                    if frame.lexed_to <= to {
                        frame.lexed_to = to;
                        frame.at_line_start = true;
                    }
                }
            }
        }
        true
    }

    /// Everything made so far but the released tokens: expansions (for
    /// [`Preprocessed::site`]), includes, macros and diagnostics.
    pub fn preprocessed(&self) -> &Preprocessed {
        &self.preprocessor.out
    }

    pub fn db(&self) -> &SourceDb {
        self.preprocessor.db
    }

    /// What was made; its tokens are the ones never released.
    pub fn finish(self) -> Preprocessed {
        self.preprocessor.out
    }
}

/// A token inside the preprocessor: a [`PpToken`] plus cpp's "painted"
/// mark, set on a macro name met inside its own expansion so that it is
/// never expanded again, wherever it travels.
#[derive(Clone, Copy, Debug)]
struct Tok {
    kind: TokenKind,
    painted: bool,
    span: Span,
    expansion: ExpansionId,
}

impl Tok {
    fn written(kind: TokenKind, span: Span) -> Tok {
        Tok {
            kind,
            painted: false,
            span,
            expansion: ExpansionId::NONE,
        }
    }
}

/// An error found deep in a directive, small enough to pass back through
/// `Result`s; it becomes a [`Diagnostic`] when reported.
#[derive(Debug)]
struct Problem {
    code: &'static str,
    span: Span,
    message: String,
}

impl Problem {
    fn new(code: &'static str, span: Span, message: impl Into<String>) -> Self {
        Problem {
            code,
            span,
            message: message.into(),
        }
    }
}

impl From<Problem> for Diagnostic {
    fn from(problem: Problem) -> Self {
        Diagnostic::error(problem.code, problem.span, problem.message)
    }
}

/// Names and keywords: anything cpp would take for an identifier.
fn is_name_like(kind: TokenKind) -> bool {
    kind == TokenKind::Name
        || (TokenKind::KwEyep as u8..=TokenKind::KwPlanar as u8).contains(&(kind as u8))
}

struct Preprocessor<'a> {
    db: &'a mut SourceDb,
    options: &'a Options,
    loader: &'a dyn FileLoader,
    out: Preprocessed,

    /// The file being read is last; below it, the files that include it.
    frames: Vec<FileFrame>,
    /// Lexed, not yet consumed tokens of the last frame. A batch always ends
    /// at a directive, so it is empty whenever a frame is pushed or popped.
    batch: Vec<Lexeme>,
    batch_pos: usize,
    /// Every file read in this run, by normalised path.
    loaded: FxHashMap<PathBuf, FileId>,
    /// The include that first pulled each file in.
    first_inclusion: FxHashMap<FileId, usize>,

    macros: MacroTable,
    /// Macro output waiting to be rescanned, innermost last.
    contexts: Vec<Context>,
    spare_buffers: Vec<Vec<Tok>>,
    /// One token read ahead while looking for a function-like macro's `(`.
    pushback: Option<Tok>,
    /// Contexts below this index belong to an enclosing isolated expansion.
    floor: usize,
    /// How many isolated expansions (macro arguments, `#if` lines) are
    /// running; while any is, the end of its tokens is the end of input.
    isolation: u32,
    mode: Mode,
    substituted: usize,
    depth_limit_reported: bool,
    invalid_character_reports: FxHashMap<FileId, usize>,
    /// Set by a runaway-expansion error: everything after it is dropped.
    stopped: bool,
    /// Tokens made and then let go by the reader ([`TokenSource::release`]).
    released: usize,
}

impl<'a> Preprocessor<'a> {
    fn new(db: &'a mut SourceDb, options: &'a Options, loader: &'a dyn FileLoader) -> Self {
        Preprocessor {
            db,
            options,
            loader,
            out: Preprocessed::default(),
            frames: Vec::new(),
            batch: Vec::new(),
            batch_pos: 0,
            loaded: FxHashMap::default(),
            first_inclusion: FxHashMap::default(),
            macros: MacroTable::default(),
            contexts: Vec::new(),
            spare_buffers: Vec::new(),
            pushback: None,
            floor: 0,
            isolation: 0,
            mode: Mode::Text,
            substituted: 0,
            depth_limit_reported: false,
            invalid_character_reports: FxHashMap::default(),
            stopped: false,
            released: 0,
        }
    }

    /// Preprocesses until at least `count` tokens are pending, or one written
    /// in the root after offset `past`; false when the input has ended.
    fn run_until(&mut self, count: usize, past: u32) -> bool {
        while self.out.tokens.len() < count && !self.made_past(past) {
            if self.pushback.is_none() && self.drop_finished_contexts() {
                self.stream_plain_tokens(count, past);
            }
            match self.next_item() {
                Item::Token(tok) => {
                    if let Some(tok) = self.expand_or_keep(tok) {
                        self.emit(tok);
                    }
                }
                Item::End => {
                    if self.frames.is_empty() || self.stopped {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// Whether the last token made is written in the root after `past`.
    fn made_past(&self, past: u32) -> bool {
        let root = self.out.root;
        self.out
            .tokens
            .last()
            .is_some_and(|t| t.is_written_in(root) && t.span.start > past)
    }

    /// Every token made in this run, released ones included.
    fn made(&self) -> usize {
        self.released + self.out.tokens.len()
    }

    /// Queues the root and the `-D` file; false if the root is refused.
    fn start(&mut self, root: FileId) -> bool {
        self.out.root = root;
        let file = self.db.get(root);
        let size = file.text.len() as u64;
        if size > self.file_size_limit() {
            let message = too_large_message(&file.name, size, self.file_size_limit());
            self.report(Diagnostic::error(
                "file-too-large",
                Span::new(root, 0, 0),
                message,
            ));
            return false;
        }
        if let Some(path) = file.path.as_deref() {
            self.loaded.insert(files::normalize(path), root);
        }
        self.push_frame(root, None);
        self.warn_invalid_utf8(root);
        if !self.options.defines.is_empty() {
            let text = command_line_text(&self.options.defines);
            let id = self
                .db
                .add(SourceFile::from_text("<command line>", None, text));
            // On top of the root, so its definitions come first.
            self.push_frame(id, None);
        }
        true
    }

    /// Spans are 32-bit, so no file may be larger than that, whatever the
    /// limit says.
    fn file_size_limit(&self) -> u64 {
        self.options.limits.max_file_size.min(u64::from(u32::MAX))
    }

    fn emit(&mut self, tok: Tok) {
        if self.made() >= self.options.limits.max_expanded_tokens {
            let span = self.visible_span(tok.span, tok.expansion);
            self.report_token_limit(span);
            return;
        }
        if tok.kind == TokenKind::Error {
            // Written stray characters were reported as read; these come
            // from a macro body and are reported where the macro is used.
            self.report_invalid_characters(tok.span, tok.expansion);
            return;
        }
        self.out.tokens.push(PpToken {
            kind: tok.kind,
            span: tok.span,
            expansion: tok.expansion,
        });
    }

    fn report_token_limit(&mut self, span: Span) {
        let limit = self.options.limits.max_expanded_tokens;
        self.report(
            Diagnostic::error(
                "expansion-limit",
                span,
                format!("the scene expands to more than {limit} tokens (the expansion-tokens limit); preprocessing stopped here"),
            )
            .with_note("a macro that uses another macro several times, level upon level, doubles its output at every level"),
        );
        self.stopped = true;
    }

    /// Adds the include chain of the diagnostic's file and stores it.
    /// After a stop nothing more is said: what follows would be noise.
    fn report(&mut self, mut diagnostic: Diagnostic) {
        if self.stopped {
            return;
        }
        let chain = self.include_chain(diagnostic.span.file);
        diagnostic = with_include_chain(self.db, diagnostic, &chain);
        self.out.diagnostics.push(diagnostic);
    }

    /// The `#include` lines that lead from the root to `file`, innermost
    /// first. The files being read now give the exact chain; a file read
    /// earlier (a macro defined in a header) is placed by its first include.
    fn include_chain(&self, file: FileId) -> Vec<Span> {
        let mut chain = Vec::new();
        if let Some(index) = self.frames.iter().rposition(|frame| frame.file == file) {
            for frame in self.frames[..=index].iter().rev() {
                match frame.include {
                    Some(include) => chain.push(self.out.includes[include].directive),
                    None => break,
                }
            }
            return chain;
        }
        let mut current = file;
        while let Some(&include) = self.first_inclusion.get(&current) {
            let directive = self.out.includes[include].directive;
            if chain.len() > self.options.limits.max_include_depth || chain.contains(&directive) {
                break;
            }
            chain.push(directive);
            current = directive.file;
        }
        chain
    }

    /// Where the user sees `span`: itself when written, else the site of
    /// the outermost expansion that produced it.
    fn visible_span(&self, span: Span, expansion: ExpansionId) -> Span {
        let mut site = span;
        let mut next = expansion.index();
        while let Some(index) = next {
            let Some(expansion) = self.out.expansions.get(index) else {
                break;
            };
            site = expansion.site;
            next = expansion.parent.index().filter(|&parent| parent < index);
        }
        site
    }

    fn report_invalid_characters(&mut self, span: Span, expansion: ExpansionId) {
        let file = self.db.get(span.file);
        let replaced = file
            .invalid_bytes
            .partition_point(|b| b.offset < span.start);
        let replaced_in_span = file.invalid_bytes[replaced..]
            .iter()
            .take_while(|b| b.offset < span.end)
            .count();
        if replaced_in_span == span.len() as usize {
            // Bytes that were not UTF-8 already have their own warning.
            return;
        }
        let reported = self.invalid_character_reports.entry(span.file).or_insert(0);
        *reported += 1;
        if *reported > MAX_INVALID_CHARACTER_REPORTS {
            if *reported == MAX_INVALID_CHARACTER_REPORTS + 1 {
                let message = "more characters in this file are not part of the scene language; they are not listed";
                self.report(Diagnostic::error("invalid-character", span, message));
            }
            return;
        }
        let text = self.db.get(span.file).slice(span);
        let message = match text.chars().count() {
            1 => {
                let c = text.chars().next().unwrap_or('?');
                format!(
                    "the character `{}` (U+{:04X}) is not part of the scene language",
                    c.escape_debug(),
                    c as u32
                )
            }
            n if n <= 16 => format!(
                "the characters `{}` are not part of the scene language",
                text.escape_debug()
            ),
            n => format!("{n} characters here are not part of the scene language"),
        };
        let mut diagnostic = Diagnostic::error("invalid-character", span, message);
        if let Some(first) = self
            .out
            .expansions
            .get(expansion.index().unwrap_or(usize::MAX))
        {
            let site = self.visible_span(span, expansion);
            diagnostic = diagnostic.with_related(
                site,
                format!("in the expansion of macro `{}`", first.macro_name),
            );
        }
        self.report(diagnostic);
    }

    fn warn_invalid_utf8(&mut self, id: FileId) {
        const MAX_WARNINGS: usize = 100;
        let file = self.db.get(id);
        let mut runs: Vec<(u32, Vec<u8>)> = Vec::new();
        for invalid in &file.invalid_bytes {
            match runs.last_mut() {
                Some((start, bytes)) if *start + bytes.len() as u32 == invalid.offset => {
                    bytes.push(invalid.byte)
                }
                _ => runs.push((invalid.offset, vec![invalid.byte])),
            }
        }
        let total = runs.len();
        for (start, bytes) in runs.into_iter().take(MAX_WARNINGS) {
            let span = Span::new(id, start, start + bytes.len() as u32);
            let listed: Vec<String> = bytes.iter().take(8).map(|b| format!("0x{b:02X}")).collect();
            let listed = if bytes.len() > 8 {
                format!("{} ...", listed.join(" "))
            } else {
                listed.join(" ")
            };
            let message = if bytes.len() == 1 {
                format!("byte {listed} is not UTF-8 (a Latin-1 file?); read as `?`")
            } else {
                format!(
                    "bytes {listed} are not UTF-8 (a Latin-1 file?); read as `{}`",
                    "?".repeat(bytes.len().min(8))
                )
            };
            self.report(Diagnostic::warning("invalid-utf8", span, message));
        }
        if total > MAX_WARNINGS {
            let last = self.db.get(id).invalid_bytes.last().map_or(0, |b| b.offset);
            let span = Span::new(id, last, last + 1);
            let message = format!(
                "{} more runs of bytes that are not UTF-8 are not listed",
                total - MAX_WARNINGS
            );
            self.report(Diagnostic::warning("invalid-utf8", span, message));
        }
    }

    fn push_frame(&mut self, file: FileId, include: Option<usize>) {
        debug_assert!(self.batch_pos == self.batch.len());
        let text: SourceText = self.db.get(file).text.clone();
        self.frames.push(FileFrame::new(file, text, include));
    }
}

/// Stray characters listed per file; a binary file would list thousands.
const MAX_INVALID_CHARACTER_REPORTS: usize = 100;

fn too_large_message(name: &str, size: u64, limit: u64) -> String {
    format!("`{name}` is {size} bytes, more than the file-size limit of {limit} bytes")
}

/// The text of the synthetic `<command line>` file: one `#define` per -D.
fn command_line_text(defines: &[(String, Option<String>)]) -> String {
    let mut text = String::new();
    for (name, value) in defines {
        let value = value.as_deref().unwrap_or("1");
        // One option is one line, whatever it holds.
        let value = value.replace(['\r', '\n'], " ");
        text.push_str("#define ");
        text.push_str(&name.replace(['\r', '\n'], " "));
        text.push(' ');
        text.push_str(&value);
        if value.ends_with('\\') {
            text.push(' ');
        }
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use raykit_lexer::KEYWORDS;

    #[test]
    fn name_like_is_names_and_keywords() {
        for &keyword in KEYWORDS {
            assert!(is_name_like(keyword), "{keyword:?}");
        }
        for kind in [
            TokenKind::Name,
            TokenKind::Number,
            TokenKind::Filename,
            TokenKind::Caret,
            TokenKind::Error,
            TokenKind::Directive,
            TokenKind::LParen,
        ] {
            assert_eq!(is_name_like(kind), kind == TokenKind::Name, "{kind:?}");
        }
    }

    #[test]
    fn tokens_stay_small() {
        assert!(std::mem::size_of::<PpToken>() <= 24);
        assert!(std::mem::size_of::<Tok>() <= 24);
    }

    #[test]
    fn command_line_defines_are_one_line_each() {
        let text = command_line_text(&[
            ("A".into(), None),
            ("B".into(), Some("x\ny".into())),
            ("C".into(), Some("ends\\".into())),
        ]);
        assert_eq!(text, "#define A 1\n#define B x y\n#define C ends\\ \n");
    }
}
