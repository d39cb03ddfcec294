//! The lexer's hot path. Scenes are mostly blanks, numbers, names and
//! signs, and the logos automaton spends several branches on every byte of
//! those; here each of them is read by a loop over a byte class, and a name
//! is told from a keyword by one table probe. A token that starts any other
//! way (`/`, `#`, `.`, a stray character) and a name directly followed by
//! `/` (perhaps a file name) are handed to logos, which keeps no state
//! between tokens, so a lexer started at that token gives exactly what
//! lexing the whole text would. The tests hold both paths to the same
//! tokens.

use logos::Logos;

use crate::{Token, TokenKind, KEYWORDS};

pub(crate) struct Lexer<'a> {
    text: &'a str,
    at: usize,
    base: u32,
}

impl<'a> Lexer<'a> {
    pub(crate) fn new(text: &'a str, base: u32) -> Self {
        Lexer { text, at: 0, base }
    }

    /// The kind and end of the token starting at `start`, by logos. Kept
    /// out of line: it is the rare branch of a loop inlined into callers.
    #[inline(never)]
    fn by_automaton(&self, start: usize) -> (TokenKind, usize) {
        let mut lexer = TokenKind::lexer(&self.text[start..]);
        let kind = lexer
            .next()
            .map_or(TokenKind::Error, |kind| kind.unwrap_or(TokenKind::Error));
        (kind, start + lexer.span().end)
    }
}

impl Iterator for Lexer<'_> {
    type Item = Token;

    // Inlined into the caller's loop, where the position stays in a
    // register: a call per token would cost about as much as reading it.
    #[inline(always)]
    fn next(&mut self) -> Option<Token> {
        let bytes = self.text.as_bytes();
        let start = self.at;
        let first = *bytes.get(start)?;
        let (kind, end) = match first {
            b' ' | b'\t' | 0x0b | 0x0c => (TokenKind::Whitespace, run_end(bytes, start + 1, BLANK)),
            b'\n' => (TokenKind::Newline, start + 1),
            b'\r' if bytes.get(start + 1) == Some(&b'\n') => (TokenKind::Newline, start + 2),
            b'\r' => (TokenKind::Newline, start + 1),
            b'0'..=b'9' => (TokenKind::Number, number_end(bytes, start)),
            b'a'..=b'z' | b'A'..=b'Z' => {
                let end = run_end(bytes, start + 1, NAME);
                if bytes.get(end) == Some(&b'/') {
                    self.by_automaton(start)
                } else {
                    let kind = keyword_at(bytes, start, end).unwrap_or(TokenKind::Name);
                    (kind, end)
                }
            }
            b'(' => (TokenKind::LParen, start + 1),
            b')' => (TokenKind::RParen, start + 1),
            b',' => (TokenKind::Comma, start + 1),
            b'+' => (TokenKind::Plus, start + 1),
            b'-' => (TokenKind::Minus, start + 1),
            b'*' => (TokenKind::Star, start + 1),
            b'%' => (TokenKind::Percent, start + 1),
            b'^' => (TokenKind::Caret, start + 1),
            _ => self.by_automaton(start),
        };
        self.at = end;
        Some(Token {
            kind,
            start: self.base + start as u32,
            len: (end - start) as u32,
        })
    }
}

/// Byte classes, one bit each, looked up in [`CLASSES`].
const BLANK: u8 = 1;
const DIGIT: u8 = 2;
/// What may follow the first letter of a name: `[a-zA-Z0-9._-]`.
const NAME: u8 = 4;

static CLASSES: [u8; 256] = {
    let mut classes = [0; 256];
    let mut byte = 0;
    while byte < 256 {
        let b = byte as u8;
        if matches!(b, b' ' | b'\t' | 0x0b | 0x0c) {
            classes[byte] |= BLANK;
        }
        if b.is_ascii_digit() {
            classes[byte] |= DIGIT;
        }
        if b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-') {
            classes[byte] |= NAME;
        }
        byte += 1;
    }
    classes
};

/// The end of the run of bytes of `class` that continues at `from`.
#[inline(always)]
fn run_end(bytes: &[u8], from: usize, class: u8) -> usize {
    let mut end = from;
    while end < bytes.len() && CLASSES[usize::from(bytes[end])] & class != 0 {
        end += 1;
    }
    end
}

/// The end of `[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?` starting at `start`,
/// which is a digit: the longest match, as logos takes it.
#[inline(always)]
fn number_end(bytes: &[u8], start: usize) -> usize {
    let mut end = run_end(bytes, start + 1, DIGIT);
    if bytes.get(end) == Some(&b'.') {
        end = run_end(bytes, end + 1, DIGIT);
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut exponent = end + 1;
        if matches!(bytes.get(exponent), Some(b'+' | b'-')) {
            exponent += 1;
        }
        // `1e` and `1e+` are a number and a name: the exponent needs a digit.
        if bytes.get(exponent).is_some_and(u8::is_ascii_digit) {
            end = run_end(bytes, exponent + 1, DIGIT);
        }
    }
    end
}

/// A keyword in the table of keywords: its spelling as a little-endian
/// number (see [`spelled`]) and its kind.
#[derive(Clone, Copy)]
struct KeywordSlot {
    spelling: u128,
    kind: TokenKind,
}

/// The keyword table's size: with this many slots, [`keyword_slot`] puts
/// every keyword in a slot of its own.
const KEYWORD_SLOTS: usize = 512;

/// The longest spelling of a keyword; it must fit a u128.
const LONGEST_KEYWORD: usize = {
    let mut longest = 0;
    let mut i = 0;
    while i < KEYWORDS.len() {
        if let Some(text) = KEYWORDS[i].keyword_text() {
            if text.len() > longest {
                longest = text.len();
            }
        }
        i += 1;
    }
    assert!(longest <= 16, "a keyword too long to pack into a u128");
    longest
};

/// The slot of a spelling. The multiplier was found by search; building
/// [`KEYWORD_TABLE`] fails to compile if two keywords ever share a slot.
const fn keyword_slot(spelling: u128) -> usize {
    let folded = (spelling as u64).wrapping_add((spelling >> 64) as u64);
    (folded.wrapping_mul(0xea8b_6181_72f7_8fe5) >> (64 - KEYWORD_SLOTS.trailing_zeros())) as usize
}

/// Every keyword in its slot. An empty slot's spelling is 0, which no name
/// packs to, since a name starts with a letter.
static KEYWORD_TABLE: [KeywordSlot; KEYWORD_SLOTS] = {
    let empty = KeywordSlot {
        spelling: 0,
        kind: TokenKind::Name,
    };
    let mut table = [empty; KEYWORD_SLOTS];
    let mut i = 0;
    while i < KEYWORDS.len() {
        let Some(text) = KEYWORDS[i].keyword_text() else {
            panic!("KEYWORDS holds a kind that is no keyword");
        };
        let bytes = text.as_bytes();
        let mut spelling = 0;
        let mut at = 0;
        while at < bytes.len() {
            spelling |= (bytes[at] as u128) << (8 * at);
            at += 1;
        }
        let slot = keyword_slot(spelling);
        assert!(table[slot].spelling == 0, "two keywords share a slot");
        table[slot] = KeywordSlot {
            spelling,
            kind: KEYWORDS[i],
        };
        i += 1;
    }
    table
};

/// The keyword spelled by the name `bytes[start..end]`, if it is one.
#[inline(always)]
fn keyword_at(bytes: &[u8], start: usize, end: usize) -> Option<TokenKind> {
    let length = end - start;
    if length > LONGEST_KEYWORD {
        return None;
    }
    let spelling = spelled(bytes, start, length);
    let slot = &KEYWORD_TABLE[keyword_slot(spelling)];
    (slot.spelling == spelling).then_some(slot.kind)
}

/// The `length` (at most 16) bytes at `start` as a little-endian number.
#[inline(always)]
fn spelled(bytes: &[u8], start: usize, length: usize) -> u128 {
    let word = match bytes.get(start..start + 16) {
        // One load and a mask, where the text goes on far enough.
        Some(word) => u128::from_le_bytes(word.try_into().expect("16 bytes")),
        None => {
            let mut word = [0; 16];
            word[..length].copy_from_slice(&bytes[start..start + length]);
            u128::from_le_bytes(word)
        }
    };
    word & (u128::MAX >> (8 * (16 - length)))
}
