//! The formatter: rewrites a scene file in raykit's canonical style (see
//! the README) while changing nothing but the layout.
//!
//! # Why it works from the written tokens, not the syntax tree
//!
//! The formatter must reproduce the file as the user wrote it: macro uses
//! such as `EXPAND(0.7)` or a bare `IMAGEFILE` where a filename goes,
//! `#if` branches not taken, comments, numbers spelled `1.` or `.5`. The
//! syntax tree is built from the preprocessed tokens, which have lost all
//! of that. So the formatter works from the lossless token stream of
//! [`raykit_lexer::tokenize`] and only ever rewrites trivia: it emits every
//! non-trivia token of the input, in order, with its exact spelling, and
//! decides only what goes between them (nothing, a space, or a line break
//! and an indentation). Three of the formatter's guarantees follow from
//! that shape alone, whatever the layout decides:
//!
//! - the token sequence without trivia is the same before and after
//!   (inserting whitespace between two tokens never merges them, and
//!   tokens that touch are kept touching);
//! - every comment survives, byte for byte;
//! - the scene is the same, since the preprocessor and the parser see the
//!   same tokens — directive lines are kept whole, first on their lines,
//!   and a `#` that cpp would not read as a directive (one after a token)
//!   stays after its token.
//!
//! Idempotence follows from the layout being a function of the significant
//! tokens and of where comments and blank lines stand relative to them,
//! which the output preserves: a comment that ended its line still does,
//! one that started its line still does, a blank line between items stays
//! one blank line.
//!
//! # A keyword-led layout engine
//!
//! Rayshade's syntax is keyword-led, so item boundaries are found from
//! keywords even where a macro hides the arguments (`shape.rs` holds what
//! the engine knows: which keywords start items, which start continuation
//! clauses, the surface components' value counts, the vertex shapes).
//! Significant tokens are first grouped into atoms (a signed number, a
//! parenthesised expression or a macro call is one atom, never split), then
//! the engine walks the items with an explicit stack of open aggregates.
//! A wrong guess about an argument (a macro standing for three numbers,
//! say) can only make the layout less pretty, never change the scene.
//!
//! # What is kept as written
//!
//! An item the engine cannot place (atoms that start no item, a `(` never
//! closed, a stray character, an aggregate never closed) or that holds a
//! syntax error reported by the parser is copied byte for byte, from the
//! start of its line. The parser sees only the `#if` branches taken; code
//! in the others is formatted where the engine can place it and copied
//! where it cannot. Directive lines and the insides of comments are copied
//! too: trailing blanks inside them are part of their text.
//!
//! Range formatting ([`format_range`]) formats the whole file and replaces
//! only the items that overlap the range, which is exact because the text
//! between two tokens depends only on the tokens around it.

mod atoms;
mod emit;
mod layout;
mod shape;

use std::ops::Range;
use std::path::Path;

use raykit_config::FormatConfig;
use raykit_lexer::{Token, TokenKind};
use raykit_preprocessor::FileLoader;
use raykit_span::{SourceDb, SourceFile};

pub use raykit_preprocessor::{NoFiles, Options as PreprocessOptions};

/// One level of indentation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Indent {
    Tab,
    Spaces(u8),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormatOptions {
    pub indent: Indent,
}

impl Default for FormatOptions {
    /// A tab: what rayshade's own example scenes use.
    fn default() -> Self {
        FormatOptions {
            indent: Indent::Tab,
        }
    }
}

impl FormatOptions {
    /// From `raykit.toml`'s `[format]`. Setting `indent-width` alone asks
    /// for spaces; `use-tabs = true` wins over a width.
    pub fn from_config(config: &FormatConfig) -> Self {
        let use_tabs = config.use_tabs.unwrap_or(config.indent_width.is_none());
        let indent = if use_tabs {
            Indent::Tab
        } else {
            Indent::Spaces(config.indent_width.unwrap_or(4))
        };
        FormatOptions { indent }
    }

    fn indent_text(&self) -> String {
        match self.indent {
            Indent::Tab => "\t".to_owned(),
            Indent::Spaces(width) => " ".repeat(usize::from(width)),
        }
    }
}

/// Byte offsets in `text` where the parser reports a syntax error, after
/// preprocessing it as rayshade would. `path` places the file so that
/// `#include` resolves through `loader`; errors inside included files are
/// not this file's and are left out.
pub fn syntax_error_offsets(
    text: &str,
    path: Option<&Path>,
    preprocess: &PreprocessOptions,
    loader: &dyn FileLoader,
) -> Vec<u32> {
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_text(
        "<formatted>",
        path.map(Path::to_path_buf),
        text,
    ));
    let preprocessed = raykit_preprocessor::preprocess(&mut db, root, preprocess, loader);
    if let Some(deep) = first_too_deep(&preprocessed) {
        // Not parsed: dropping a syntax tree recurses once per level, and a
        // tree this deep would overflow the stack. The item that goes too
        // deep is kept as written, as an item with a syntax error is.
        let site = preprocessed.site(deep);
        return vec![if site.file == root { site.start } else { 0 }];
    }
    raykit_parser::parse(&preprocessed, &db, root)
        .diagnostics
        .iter()
        .filter(|diagnostic| diagnostic.is_error() && diagnostic.span.file == root)
        .map(|diagnostic| diagnostic.span.start)
        .collect()
}

/// How deep the syntax tree of a checked file may be, bounded from its
/// tokens: one level per open aggregate and per token inside parentheses
/// (an expression's tree is no deeper than its tokens are many). Far above
/// any real scene, and low enough that dropping the tree fits a thread's
/// stack even in a debug build.
const MAX_CHECKED_DEPTH: usize = 1_000;

/// The first token at which the tree could grow deeper than
/// [`MAX_CHECKED_DEPTH`].
fn first_too_deep(
    preprocessed: &raykit_preprocessor::Preprocessed,
) -> Option<&raykit_preprocessor::PpToken> {
    let (mut aggregates, mut parens, mut in_parens) = (0usize, 0usize, 0usize);
    preprocessed.tokens.iter().find(|token| {
        match token.kind {
            kind if shape::is_aggregate(kind) => aggregates += 1,
            TokenKind::KwEnd => aggregates = aggregates.saturating_sub(1),
            TokenKind::LParen => parens += 1,
            TokenKind::RParen => parens = parens.saturating_sub(1),
            _ => {}
        }
        in_parens = if parens > 0 { in_parens + 1 } else { 0 };
        aggregates + in_parens > MAX_CHECKED_DEPTH
    })
}

/// Formats `text` on its own: includes are not followed, so macros defined
/// in included files are unknown and an item whose parse needs them is kept
/// as written.
pub fn format(text: &str, options: &FormatOptions) -> String {
    format_file(text, None, &PreprocessOptions::default(), &NoFiles, options)
}

/// Formats the file at `path` whose text is `text`, finding the regions to
/// keep as written with [`syntax_error_offsets`]. That check and the
/// layout are independent until the very end, so they run side by side.
pub fn format_file(
    text: &str,
    path: Option<&Path>,
    preprocess: &PreprocessOptions,
    loader: &(dyn FileLoader + Sync),
    options: &FormatOptions,
) -> String {
    std::thread::scope(|scope| {
        let check = scope.spawn(|| syntax_error_offsets(text, path, preprocess, loader));
        let mut formatter = Formatter::new(text);
        // Should the check ever panic (its message is printed then), the
        // file is still formatted as if it had no syntax error: the output
        // keeps every token, so it is safe, only possibly less careful.
        let errors = check.join().unwrap_or_default();
        formatter.finish(text, &errors, options).text
    })
}

/// Formats `text`, keeping the items that hold `syntax_errors` (byte
/// offsets, as from [`syntax_error_offsets`] or the language server's last
/// analysis) as written.
pub fn format_source(text: &str, syntax_errors: &[u32], options: &FormatOptions) -> String {
    Formatter::new(text)
        .finish(text, syntax_errors, options)
        .text
}

/// A replacement of `range` in the original text by `new_text`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextEdit {
    pub range: Range<usize>,
    pub new_text: String,
}

/// The edit that formats the items overlapping `range` (byte offsets) and
/// leaves the rest of `text` alone; `None` when they are formatted already
/// or the range holds no token.
pub fn format_range(
    text: &str,
    syntax_errors: &[u32],
    range: Range<usize>,
    options: &FormatOptions,
) -> Option<TextEdit> {
    let mut formatter = Formatter::new(text);
    let emitted = formatter.finish(text, syntax_errors, options);
    let tokens: Vec<Token> = formatter
        .sig
        .iter()
        .map(|&t| formatter.tokens[t as usize])
        .collect();
    let first = tokens.partition_point(|token| (token.end() as usize) <= range.start);
    let last = tokens
        .partition_point(|token| (token.start as usize) < range.end.max(range.start + 1))
        .checked_sub(1)?;
    if first > last {
        return None;
    }
    let (first_item, last_item) = (
        formatter.layout.item_around(first as u32),
        formatter.layout.item_around(last as u32),
    );
    let mut cover = first_item.start.min(last_item.start)..first_item.end.max(last_item.end);
    // A verbatim region is copied whole or not at all.
    for region in &formatter.layout.verbatim {
        if region.start < cover.end && cover.start < region.end {
            cover = cover.start.min(region.start)..cover.end.max(region.end);
        }
    }
    let end_in = |sig: u32| tokens[sig as usize].end() as usize;
    let end_out = |sig: u32| (emitted.sig_starts[sig as usize] + tokens[sig as usize].len) as usize;
    let (from_in, from_out) = match cover.start.checked_sub(1) {
        Some(before) => (end_in(before), end_out(before)),
        None => (0, 0),
    };
    let (to_in, to_out) = (end_in(cover.end - 1), end_out(cover.end - 1));
    let new_text = &emitted.text[from_out..to_out];
    (new_text != &text[from_in..to_in]).then(|| TextEdit {
        range: from_in..to_in,
        new_text: new_text.to_owned(),
    })
}

/// One formatting run: the tokens and their layout.
struct Formatter {
    tokens: Vec<Token>,
    /// Indices in `tokens` of the significant tokens: all but trivia and
    /// directive lines.
    sig: Vec<u32>,
    kinds: Vec<TokenKind>,
    layout: layout::Layout,
}

impl Formatter {
    fn new(text: &str) -> Self {
        let tokens = raykit_lexer::tokenize(text);
        let mut sig = Vec::with_capacity(tokens.len() / 2);
        let mut kinds = Vec::with_capacity(tokens.len() / 2);
        let mut gaps = Vec::with_capacity(tokens.len() / 2);
        let mut previous_end = None;
        let mut directive_since = false;
        for (index, token) in tokens.iter().enumerate() {
            if token.kind == TokenKind::Directive {
                directive_since = true;
            }
            if token.kind.is_trivia() || token.kind == TokenKind::Directive {
                continue;
            }
            gaps.push(if std::mem::take(&mut directive_since) {
                layout::Gap::Directive
            } else if previous_end == Some(token.start) {
                layout::Gap::Touching
            } else {
                layout::Gap::Trivia
            });
            previous_end = Some(token.end());
            sig.push(index as u32);
            kinds.push(token.kind);
        }
        let layout = layout::layout(&kinds, &gaps);
        Formatter {
            tokens,
            sig,
            kinds,
            layout,
        }
    }

    /// Keeps the items holding `syntax_errors` (byte offsets) as written
    /// and writes the output.
    fn finish(
        &mut self,
        text: &str,
        syntax_errors: &[u32],
        options: &FormatOptions,
    ) -> emit::Emitted {
        let (tokens, sig) = (&self.tokens, &self.sig);
        let error_tokens: Vec<u32> = syntax_errors
            .iter()
            .map(|&offset| {
                let at = sig.partition_point(|&t| tokens[t as usize].end() <= offset);
                at.min(sig.len().saturating_sub(1)) as u32
            })
            .collect();
        self.layout.keep_as_written(&error_tokens);
        let indent = options.indent_text();
        let newline = match tokens.iter().find(|t| t.kind == TokenKind::Newline) {
            Some(first) if &text[first.range()] == "\r\n" => "\r\n",
            _ => "\n",
        };
        emit::Emitter::new(text, &self.layout, &self.kinds, &indent, newline).run(tokens, sig)
    }
}
