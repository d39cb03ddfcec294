//! Reading files: the stack of files being read, the lexer batches that
//! feed macro expansion, and finding and loading included files.

use std::io;
use std::path::{Component, Path, PathBuf};

use raykit_diagnostics::Diagnostic;
use raykit_lexer::significant::{significant_tokens, SignificantToken};
use raykit_lexer::TokenKind;
use raykit_span::{FileId, SourceFile, SourceText, Span};

use crate::directive::Conditional;
use crate::expand::Item;
use crate::{is_name_like, too_large_message, ExpansionId, PpToken, Preprocessor, Tok};

/// Tokens lexed per batch on the general path: enough that restarting the
/// lexer costs nothing, few enough that the fast path soon takes over again.
const BATCH: usize = 128;

/// A file being read.
pub(crate) struct FileFrame {
    pub file: FileId,
    pub text: SourceText,
    /// Where the next batch starts lexing.
    pub lexed_to: u32,
    pub at_line_start: bool,
    /// Open `#if` groups of this file, innermost last.
    pub conditionals: Vec<Conditional>,
    /// Whether the innermost group skips its text.
    pub skipping: bool,
    /// The include that opened this file; None for the root and `-D` file.
    pub include: Option<usize>,
    /// Whether any token or directive has been read yet.
    pub seen_anything: bool,
    /// The macro of an include guard (`#ifndef X` as the file's first
    /// line): while it is defined, including the file again is harmless.
    pub guard: Option<Box<str>>,
}

impl FileFrame {
    pub fn new(file: FileId, text: SourceText, include: Option<usize>) -> Self {
        FileFrame {
            file,
            text,
            lexed_to: 0,
            at_line_start: true,
            conditionals: Vec::new(),
            skipping: false,
            include,
            seen_anything: false,
            guard: None,
        }
    }
}

/// A significant token as lexed, before it is known to be obeyed text.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lexeme {
    pub kind: TokenKind,
    /// Only blanks and comments precede it on its line.
    pub first_on_line: bool,
    pub start: u32,
    pub end: u32,
}

/// The outcome of searching for an included file.
pub(crate) enum Lookup {
    Found { file: FileId, newly_loaded: bool },
    NotFound { tried: Vec<PathBuf> },
    Unreadable { path: PathBuf, error: io::Error },
    TooLarge { path: PathBuf, size: u64 },
}

impl Preprocessor<'_> {
    /// The next obeyed token of the file being read; directives are carried
    /// out on the way. `End` when that file ends (it is then closed).
    pub(crate) fn next_file_item(&mut self) -> Item {
        loop {
            if self.stopped {
                return Item::End;
            }
            if self.batch_pos == self.batch.len() && !self.refill() {
                self.close_file();
                return Item::End;
            }
            let lexeme = self.batch[self.batch_pos];
            self.batch_pos += 1;
            let Some(frame) = self.frames.last() else {
                return Item::End;
            };
            let span = Span::new(frame.file, lexeme.start, lexeme.end);
            match lexeme.kind {
                TokenKind::Directive => self.directive(lexeme),
                TokenKind::UnterminatedComment => {
                    self.report_unterminated_comment(span.file, span.start)
                }
                TokenKind::Error => self.report_invalid_characters(span, crate::ExpansionId::NONE),
                kind => return Item::Token(Tok::written(kind, span)),
            }
        }
    }

    /// The fast path for plain text: while no macro is being expanded,
    /// tokens that are no macro go straight to the output. Stops before the
    /// first token that needs more (a directive, a possible macro name, a
    /// stray character, the token limit) or once `wanted` tokens are
    /// pending, leaving that token as the next lexeme; or right after a
    /// token of the root that starts after `past`.
    pub(crate) fn stream_plain_tokens(&mut self, wanted: usize, past: u32) {
        if self.batch_pos != self.batch.len() || self.stopped {
            return;
        }
        let room = self
            .options
            .limits
            .max_expanded_tokens
            .saturating_sub(self.made());
        let Some(frame) = self.frames.last_mut() else {
            return;
        };
        if frame.skipping {
            return;
        }
        self.batch.clear();
        self.batch_pos = 0;
        let file = frame.file;
        let from = frame.lexed_to as usize;
        let emitted_before = self.out.tokens.len();
        let stop_at = (emitted_before + room).min(wanted);
        let mut at_line_start = frame.at_line_start;
        let mut resume_at = frame.text.len() as u32;
        for SignificantToken {
            token,
            after_line_break,
        } in significant_tokens(&frame.text, from as u32)
        {
            let kind = token.kind;
            at_line_start |= after_line_break;
            let needs_more = self.out.tokens.len() >= stop_at
                || match kind {
                    TokenKind::Directive | TokenKind::UnterminatedComment | TokenKind::Error => {
                        true
                    }
                    _ => {
                        is_name_like(kind) && self.macros.slot(&frame.text[token.range()]).is_some()
                    }
                };
            if needs_more {
                if kind == TokenKind::Error {
                    // Left for `refill`, which reports a run of them as one.
                    resume_at = token.start;
                } else {
                    self.batch.push(Lexeme {
                        kind,
                        first_on_line: at_line_start,
                        start: token.start,
                        end: token.end(),
                    });
                    resume_at = token.end();
                    at_line_start = false;
                }
                break;
            }
            at_line_start = false;
            self.out.tokens.push(PpToken {
                kind,
                span: Span::new(file, token.start, token.end()),
                expansion: ExpansionId::NONE,
            });
            if token.start > past && file == self.out.root {
                resume_at = token.end();
                break;
            }
        }
        frame.lexed_to = resume_at;
        frame.at_line_start = at_line_start;
        let stopped_before_content = self
            .batch
            .first()
            .is_none_or(|l| l.kind == TokenKind::Directive);
        frame.seen_anything |= self.out.tokens.len() > emitted_before || !stopped_before_content;
    }

    /// Lexes the next batch of the last frame; false at its end.
    fn refill(&mut self) -> bool {
        self.batch.clear();
        self.batch_pos = 0;
        let Some(frame) = self.frames.last_mut() else {
            return false;
        };
        let from = frame.lexed_to as usize;
        let mut at_line_start = frame.at_line_start;
        let mut resume_at = frame.text.len() as u32;
        for SignificantToken {
            token,
            after_line_break,
        } in significant_tokens(&frame.text, from as u32)
        {
            at_line_start |= after_line_break;
            let lexeme = Lexeme {
                kind: token.kind,
                first_on_line: at_line_start,
                start: token.start,
                end: token.end(),
            };
            at_line_start = false;
            match token.kind {
                // A directive may change what follows (skipping, another
                // file), so the batch ends with it.
                TokenKind::Directive | TokenKind::UnterminatedComment => {
                    self.batch.push(lexeme);
                    resume_at = token.end();
                    break;
                }
                _ if frame.skipping => {}
                TokenKind::Error => match self.batch.last_mut() {
                    // One message for a run of stray characters.
                    Some(last) if last.kind == TokenKind::Error && last.end == lexeme.start => {
                        last.end = lexeme.end
                    }
                    _ => self.batch.push(lexeme),
                },
                _ => {
                    self.batch.push(lexeme);
                    if self.batch.len() >= BATCH {
                        resume_at = token.end();
                        break;
                    }
                }
            }
        }
        frame.lexed_to = resume_at;
        frame.at_line_start = at_line_start;
        if self
            .batch
            .first()
            .is_some_and(|lexeme| lexeme.kind != TokenKind::Directive)
        {
            frame.seen_anything = true;
        }
        !self.batch.is_empty()
    }

    /// Ends the last file: its open `#if` groups are errors.
    fn close_file(&mut self) {
        let Some(frame) = self.frames.last() else {
            return;
        };
        let open: Vec<Span> = frame.conditionals.iter().map(|c| c.directive).collect();
        for directive in open {
            self.report(
                Diagnostic::error(
                    "unterminated-conditional",
                    directive,
                    "this conditional has no `#endif` before the end of its file",
                )
                .with_label("opened here"),
            );
        }
        self.frames.pop();
    }

    pub(crate) fn report_unterminated_comment(&mut self, file: FileId, start: u32) {
        self.report(
            Diagnostic::error(
                "unterminated-comment",
                Span::new(file, start, start + 2),
                "this comment is never closed: `*/` is missing, so the rest of the file is comment",
            )
            .with_note("rayshade itself hangs on an unterminated comment"),
        );
    }

    /// Searches for an included file as cpp does: a quoted name in the
    /// including file's directory first, then the -I directories; an
    /// angled one in the -I directories first, then the including directory.
    pub(crate) fn find_include(
        &mut self,
        requested: &str,
        angled: bool,
        includer: FileId,
    ) -> Lookup {
        let requested_path = Path::new(requested);
        let mut dirs: Vec<PathBuf> = Vec::new();
        if requested_path.is_absolute() {
            dirs.push(PathBuf::new());
        } else {
            let own_dir = self
                .db
                .get(includer)
                .path
                .as_deref()
                .map(|path| path.parent().unwrap_or(Path::new("")).to_path_buf());
            if !angled {
                dirs.extend(own_dir.clone());
            }
            dirs.extend(self.options.include_dirs.iter().cloned());
            if angled {
                dirs.extend(own_dir);
            }
        }
        let mut tried = Vec::new();
        for dir in dirs {
            let path = normalize(&dir.join(requested_path));
            if let Some(&file) = self.loaded.get(&path) {
                return Lookup::Found {
                    file,
                    newly_loaded: false,
                };
            }
            let limit = self.file_size_limit();
            if let Some(size) = self.loader.file_size(&path).filter(|&size| size > limit) {
                return Lookup::TooLarge { path, size };
            }
            match self.loader.load_at_most(&path, limit) {
                Ok(bytes) if bytes.len() as u64 > limit => {
                    return Lookup::TooLarge {
                        path,
                        size: bytes.len() as u64,
                    }
                }
                Ok(bytes) => {
                    let name = path.display().to_string();
                    let file = self
                        .db
                        .add(SourceFile::from_bytes(name, Some(path.clone()), bytes));
                    self.loaded.insert(path, file);
                    return Lookup::Found {
                        file,
                        newly_loaded: true,
                    };
                }
                Err(error) if error.kind() == io::ErrorKind::NotFound => tried.push(path),
                Err(error) => return Lookup::Unreadable { path, error },
            }
        }
        Lookup::NotFound { tried }
    }

    pub(crate) fn too_large(&self, path: &Path, size: u64) -> String {
        too_large_message(&path.display().to_string(), size, self.file_size_limit())
    }
}

/// Removes `.` and resolves `..` by the letters of the path alone (the
/// loader may not be a file system), so one file has one name.
pub(crate) fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => match out.components().next_back() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(".."),
            },
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::normalize;
    use std::path::Path;

    #[test]
    fn normalize_is_lexical() {
        assert_eq!(
            normalize(Path::new("/a/./b/../c.ray")),
            Path::new("/a/c.ray")
        );
        assert_eq!(
            normalize(Path::new("../x/./y.ray")),
            Path::new("../x/y.ray")
        );
        assert_eq!(normalize(Path::new("/../a")), Path::new("/a"));
        assert_eq!(normalize(Path::new("a/../../b")), Path::new("../b"));
    }
}
