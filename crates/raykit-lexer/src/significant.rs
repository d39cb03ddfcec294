//! The tokens a reader of scene text acts on, trivia folded away, lexed on
//! the reader's thread or, for a large file, ahead of it on another.
//!
//! A large scene is mostly short tokens between blanks: lexing is a sixth
//! of checking it, and folding away the blanks another tenth. Both depend
//! on nothing but the text, so a second core can do them while the first
//! parses. Lexing is context-free (the token at an offset depends only on
//! the text from there on), so lexing resumed at any token start of the
//! whole file's lexing gives the rest of that lexing: [`FileLexer`] serves
//! a resumption from the tokens lexed ahead when it starts at one of them,
//! and lexes directly otherwise, so both ways give the same tokens.

use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::Arc;
use std::thread::{self, JoinHandle};

use logos::Logos;

use crate::TokenKind;

/// A token that is not trivia (whitespace, a line break, a comment).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignificantToken {
    pub kind: TokenKind,
    /// A line break comes between this token and the previous one (or the
    /// offset lexing started at). One inside a comment does not count.
    pub after_line_break: bool,
    pub start: u32,
    pub end: u32,
}

/// The significant tokens of `text[from..]`, lexed here.
pub fn significant_tokens(text: &str, from: u32) -> SignificantTokens<'_> {
    SignificantTokens {
        tokens: TokenKind::lexer(&text[from as usize..]).spanned(),
        base: from,
    }
}

/// See [`significant_tokens`].
pub struct SignificantTokens<'a> {
    tokens: logos::SpannedIter<'a, TokenKind>,
    base: u32,
}

impl Iterator for SignificantTokens<'_> {
    type Item = SignificantToken;

    #[inline]
    fn next(&mut self) -> Option<SignificantToken> {
        let mut after_line_break = false;
        loop {
            let (kind, range) = self.tokens.next()?;
            match kind.unwrap_or(TokenKind::Error) {
                TokenKind::Whitespace | TokenKind::Comment => {}
                TokenKind::Newline => after_line_break = true,
                kind => {
                    return Some(SignificantToken {
                        kind,
                        after_line_break,
                        start: self.base + range.start as u32,
                        end: self.base + range.end as u32,
                    });
                }
            }
        }
    }
}

/// Files from this size on are lexed on a thread of their own; below it
/// starting the thread would cost more than it saves.
pub const LEX_AHEAD_FROM_BYTES: usize = 64 * 1024;

/// Tokens handed over at a time: a chunk (48 KiB) stays in the cache.
const CHUNK: usize = 4096;

/// The chunks in circulation: those lexed and waiting, the one being read
/// and the one being filled. Enough that the reader seldom waits, few
/// enough that they stay small; all are taken on the reader's thread
/// before the lexer thread starts, so that thread allocates nothing.
const CHUNKS: usize = 6;

/// The lexing of one file, read by offsets.
pub struct FileLexer {
    text: Arc<String>,
    ahead: Option<Ahead>,
}

impl FileLexer {
    /// Lexes on this thread.
    pub fn here(text: Arc<String>) -> Self {
        FileLexer { text, ahead: None }
    }

    /// Lexes on another thread when `text` is at least `from_bytes` long
    /// (and the thread can be started), on this one otherwise.
    pub fn ahead_from(text: Arc<String>, from_bytes: usize) -> Self {
        let ahead = (text.len() >= from_bytes)
            .then(|| Ahead::spawn(Arc::clone(&text), CHUNK))
            .flatten();
        FileLexer { text, ahead }
    }

    #[cfg(test)]
    fn ahead_in_chunks(text: Arc<String>, chunk: usize) -> Self {
        let ahead = Ahead::spawn(Arc::clone(&text), chunk);
        assert!(ahead.is_some(), "the lexer thread did not start");
        FileLexer { text, ahead }
    }

    /// The same tokens as [`significant_tokens`]`(text, from)`. Reading is
    /// expected to go forward, each resumption where a previous one stopped
    /// reading; any other offset is lexed here.
    pub fn tokens_from(&mut self, from: u32) -> Tokens<'_> {
        if let Some(ahead) = self.ahead.as_mut() {
            if let Some(starts_there) = ahead.seek(from) {
                return Tokens::Ahead {
                    ahead,
                    first_starts_there: starts_there,
                };
            }
        }
        Tokens::Here(significant_tokens(&self.text, from))
    }
}

/// The significant tokens from an offset: see [`FileLexer::tokens_from`].
pub enum Tokens<'a> {
    Ahead {
        ahead: &'a mut Ahead,
        /// No line break can precede the first token read.
        first_starts_there: bool,
    },
    Here(SignificantTokens<'a>),
}

impl Iterator for Tokens<'_> {
    type Item = SignificantToken;

    #[inline]
    fn next(&mut self) -> Option<SignificantToken> {
        match self {
            Tokens::Ahead {
                ahead,
                first_starts_there,
            } => {
                let mut token = ahead.next()?;
                token.after_line_break &= !std::mem::take(first_starts_there);
                Some(token)
            }
            Tokens::Here(tokens) => tokens.next(),
        }
    }
}

/// The receiving end of a lexer thread.
pub struct Ahead {
    /// None once the thread is told to stop.
    link: Option<Link>,
    chunk: Vec<SignificantToken>,
    next: usize,
    /// The end of the last token of the chunk before this one: 0, the
    /// start of the text, before the first chunk.
    end_before_chunk: u32,
    thread: Option<JoinHandle<()>>,
}

struct Link {
    lexed: Receiver<Vec<SignificantToken>>,
    /// Read chunks go back to the thread to be filled again.
    read: SyncSender<Vec<SignificantToken>>,
}

impl Ahead {
    fn spawn(text: Arc<String>, chunk: usize) -> Option<Ahead> {
        let (lexed_sender, lexed) = mpsc::sync_channel(CHUNKS);
        let (read, to_fill) = mpsc::sync_channel(CHUNKS);
        for _ in 0..CHUNKS {
            read.send(Vec::with_capacity(chunk)).ok()?;
        }
        let thread = thread::Builder::new()
            .name("raykit-lexer".into())
            .spawn(move || lex_in_chunks(&text, &to_fill, &lexed_sender))
            .ok()?;
        Some(Ahead {
            link: Some(Link { lexed, read }),
            chunk: Vec::new(),
            next: 0,
            end_before_chunk: 0,
            thread: Some(thread),
        })
    }

    /// Puts the next token read where lexing from `from` would start:
    /// `from` must be the end of a token lexed ahead (trivia may follow) or
    /// the start of one. Some(true) if that token starts at `from` (so no
    /// line break can precede it), None if `from` is neither.
    fn seek(&mut self, from: u32) -> Option<bool> {
        loop {
            let Some(&token) = self.chunk.get(self.next) else {
                if !self.receive() {
                    return None;
                }
                continue;
            };
            if token.start < from {
                self.next += 1;
                continue;
            }
            if token.start == from {
                return Some(true);
            }
            if self.end_before(self.next) == from {
                return Some(false);
            }
            // A reader stopping before the token it last read.
            let previous = self.next.checked_sub(1)?;
            if self.chunk[previous].start == from {
                self.next = previous;
                return Some(true);
            }
            return None;
        }
    }

    /// The end of the token before `self.chunk[at]`; 0 before the first.
    fn end_before(&self, at: usize) -> u32 {
        match at.checked_sub(1) {
            Some(previous) => self.chunk[previous].end,
            None => self.end_before_chunk,
        }
    }

    #[inline]
    fn next(&mut self) -> Option<SignificantToken> {
        if self.next == self.chunk.len() && !self.receive() {
            return None;
        }
        let token = self.chunk[self.next];
        self.next += 1;
        Some(token)
    }

    /// Swaps in the next chunk; false once the thread has sent them all.
    fn receive(&mut self) -> bool {
        let Some(link) = self.link.as_ref() else {
            return false;
        };
        let Ok(chunk) = link.lexed.recv() else {
            return false;
        };
        if let Some(last) = self.chunk.last() {
            self.end_before_chunk = last.end;
        }
        let read = std::mem::replace(&mut self.chunk, chunk);
        if read.capacity() > 0 {
            // Never full: there are only CHUNKS chunks. If the thread has
            // ended, the chunk is just dropped.
            let _ = link.read.try_send(read);
        }
        self.next = 0;
        true
    }
}

impl Drop for Ahead {
    fn drop(&mut self) {
        // With both channels closed the thread's next wait or send fails,
        // and it ends.
        self.link = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The lexer thread: fills each chunk it gets back with the next tokens.
fn lex_in_chunks(
    text: &str,
    to_fill: &Receiver<Vec<SignificantToken>>,
    lexed: &SyncSender<Vec<SignificantToken>>,
) {
    let mut tokens = significant_tokens(text, 0).peekable();
    while tokens.peek().is_some() {
        let Ok(mut chunk) = to_fill.recv() else {
            return;
        };
        chunk.clear();
        let room = chunk.capacity();
        chunk.extend(tokens.by_ref().take(room));
        if lexed.send(chunk).is_err() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Reads as the preprocessor does: a run of tokens, then resumes at the
    /// end of the last one read or, now and then, at its start, or at an
    /// offset that is no token start at all.
    fn read_in_runs(
        lexer: &mut FileLexer,
        text: &str,
        runs: &[(usize, u8)],
    ) -> Vec<SignificantToken> {
        let mut read = Vec::new();
        let mut from = 0u32;
        for &(length, how) in runs {
            let run: Vec<_> = lexer.tokens_from(from).take(length).collect();
            let Some(last) = run.last().copied() else {
                break;
            };
            read.extend(run);
            from = match how % 4 {
                0 => last.start,
                1 => (last.end + 1).min(text.len() as u32),
                _ => last.end,
            };
            while !text.is_char_boundary(from as usize) {
                from += 1;
            }
        }
        read
    }

    #[test]
    fn trivia_folds_into_line_breaks() {
        let text = "a /* x\ny */ b\n\n  c";
        let tokens: Vec<_> = significant_tokens(text, 0)
            .map(|t| (&text[t.start as usize..t.end as usize], t.after_line_break))
            .collect();
        assert_eq!(tokens, [("a", false), ("b", false), ("c", true)]);
        let from_mid: Vec<_> = significant_tokens(text, 13)
            .map(|t| t.after_line_break)
            .collect();
        assert_eq!(from_mid, [true]);
    }

    #[test]
    fn a_large_file_is_lexed_on_its_own_thread_only() {
        let small = Arc::new("sphere 1 0 0 0\n".to_string());
        assert!(FileLexer::ahead_from(small, LEX_AHEAD_FROM_BYTES)
            .ahead
            .is_none());
        let large = Arc::new("sphere 1 0 0 0\n".repeat(LEX_AHEAD_FROM_BYTES / 10));
        let mut lexer = FileLexer::ahead_from(Arc::clone(&large), LEX_AHEAD_FROM_BYTES);
        assert!(lexer
            .ahead
            .as_mut()
            .is_some_and(|ahead| ahead.seek(0).is_some()));
        assert!(lexer.tokens_from(0).eq(significant_tokens(&large, 0)));
    }

    #[test]
    fn dropping_a_lexer_mid_file_ends_its_thread() {
        let large = Arc::new("sphere 1 0 0 0\n".repeat(100_000));
        let mut lexer = FileLexer::ahead_in_chunks(large, 16);
        assert_eq!(lexer.tokens_from(0).take(10).count(), 10);
        // Joins the thread, which is blocked on a full queue: must not hang.
        drop(lexer);
    }

    proptest! {
        #[test]
        fn reading_ahead_gives_the_tokens_lexing_here_gives(
            text in "([a-z]{1,3}|[0-9.]{1,3}|[ \t]|\n|/\\*|\\*/|#|[-+()]|\u{e9}){0,200}",
            chunk in 1usize..8,
            runs in proptest::collection::vec((0usize..12, any::<u8>()), 0..40),
        ) {
            let text = Arc::new(text);
            let mut here = FileLexer::here(Arc::clone(&text));
            let mut ahead = FileLexer::ahead_in_chunks(Arc::clone(&text), chunk);
            prop_assert_eq!(
                read_in_runs(&mut ahead, &text, &runs),
                read_in_runs(&mut here, &text, &runs)
            );
        }
    }
}
