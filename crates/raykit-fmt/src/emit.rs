//! Writes the formatted text: the source's tokens in order, with the
//! layout's breaks between the significant ones, comments and directive
//! lines placed by where they stood, and verbatim regions copied byte for
//! byte.

use std::ops::Range;

use raykit_lexer::{Token, TokenKind};

use crate::layout::{Break, Layout};

/// The formatted text, and where each significant token landed in it.
pub(crate) struct Emitted {
    pub text: String,
    pub sig_starts: Vec<u32>,
}

/// What was emitted last, which decides what the next thing may share a
/// line with.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Last {
    Nothing,
    Token,
    /// A comment after something on its line.
    TrailingComment,
    /// A comment first on its line; what follows goes on the next line.
    OwnLineComment,
    /// A directive line; what follows goes on the next line.
    Directive,
}

pub(crate) struct Emitter<'a> {
    text: &'a str,
    layout: &'a Layout,
    sig_kinds: &'a [TokenKind],
    indent: &'a str,
    newline: &'static str,
    out: String,
    sig_starts: Vec<u32>,
    last: Last,
    /// Line breaks in the source since the last comment, directive or token.
    newlines: u32,
    /// Where the source line holding the current position starts.
    line_start: usize,
    /// The output may not end in a newline: it ends inside an unterminated
    /// comment or a directive continued by a final backslash.
    ends_open: bool,
}

impl<'a> Emitter<'a> {
    pub fn new(
        text: &'a str,
        layout: &'a Layout,
        sig_kinds: &'a [TokenKind],
        indent: &'a str,
        newline: &'static str,
    ) -> Self {
        Emitter {
            text,
            layout,
            sig_kinds,
            indent,
            newline,
            out: String::with_capacity(text.len() + text.len() / 4),
            sig_starts: Vec::with_capacity(sig_kinds.len()),
            last: Last::Nothing,
            newlines: 0,
            line_start: 0,
            ends_open: false,
        }
    }

    pub fn run(mut self, tokens: &[Token], sig: &[u32]) -> Emitted {
        let mut next_sig = 0usize;
        let mut next_region = 0usize;
        let mut at = 0usize;
        while at < tokens.len() {
            let token = tokens[at];
            let spelling = &self.text[token.range()];
            match token.kind {
                TokenKind::Whitespace => {}
                TokenKind::Newline => {
                    self.newlines += 1;
                    self.line_start = token.end() as usize;
                }
                TokenKind::Comment | TokenKind::UnterminatedComment => {
                    self.comment(spelling, next_sig);
                    self.ends_open = token.kind == TokenKind::UnterminatedComment;
                }
                TokenKind::Directive => {
                    self.directive(spelling, next_sig);
                    self.ends_open = spelling.ends_with('\\');
                }
                _ => {
                    let region = self.layout.verbatim.get(next_region);
                    if let Some(region) = region.filter(|r| r.start as usize == next_sig) {
                        next_region += 1;
                        let last = sig[region.end as usize - 1] as usize;
                        self.verbatim(tokens, sig, region.clone(), token.start as usize);
                        next_sig = region.end as usize;
                        at = last;
                    } else {
                        self.separator(self.layout.breaks[next_sig]);
                        self.sig_starts.push(self.out.len() as u32);
                        self.out.push_str(spelling);
                        next_sig += 1;
                    }
                    self.last = Last::Token;
                    self.newlines = 0;
                    self.ends_open = false;
                }
            }
            at += 1;
        }
        if !self.out.is_empty() && !self.ends_open {
            self.out.push_str(self.newline);
        }
        Emitted {
            text: self.out,
            sig_starts: self.sig_starts,
        }
    }

    /// A line break forced by a comment or directive before the next token.
    fn forced_break(&self) -> bool {
        match self.last {
            Last::OwnLineComment | Last::Directive => true,
            Last::TrailingComment => self.newlines > 0,
            Last::Nothing | Last::Token => false,
        }
    }

    fn start_line(&mut self, blank_line: bool, depth: u16) {
        if !self.out.is_empty() {
            self.out.push_str(self.newline);
            if blank_line {
                self.out.push_str(self.newline);
            }
        }
        for _ in 0..depth {
            self.out.push_str(self.indent);
        }
    }

    fn separator(&mut self, brk: Break) {
        match brk {
            Break::Line {
                depth,
                between_items,
            } => self.start_line(between_items && self.newlines >= 2, depth),
            Break::Space { hang } if self.forced_break() => self.start_line(false, hang),
            Break::Space { .. } => self.out.push(' '),
            Break::Join => {}
        }
    }

    /// A blank line before a comment or directive survives only between
    /// items (or at the end of the file).
    fn blank_line_allowed(&self, next_sig: usize) -> bool {
        self.newlines >= 2
            && match self.layout.breaks.get(next_sig) {
                Some(Break::Line { between_items, .. }) => *between_items,
                Some(_) => false,
                None => true,
            }
    }

    fn comment(&mut self, spelling: &str, next_sig: usize) {
        let first_on_line = self.newlines > 0 || self.last == Last::Nothing;
        if first_on_line {
            // At the depth of what it precedes; before an `end`, at the
            // depth of the body it closes, which it is about.
            let depth = match self.layout.breaks.get(next_sig) {
                Some(Break::Line { depth, .. }) => {
                    depth + u16::from(self.sig_kinds[next_sig] == TokenKind::KwEnd)
                }
                Some(Break::Space { hang }) => *hang,
                Some(Break::Join) | None => 0,
            };
            self.start_line(self.blank_line_allowed(next_sig), depth);
            self.last = Last::OwnLineComment;
        } else {
            self.out.push(' ');
            self.last = Last::TrailingComment;
        }
        self.out.push_str(spelling);
        self.newlines = 0;
    }

    fn directive(&mut self, spelling: &str, next_sig: usize) {
        // cpp reads a `#` as a directive only first on its line (after
        // blanks and comments); one after a token must stay after it.
        let first_on_line = self.newlines > 0
            || matches!(
                self.last,
                Last::Nothing | Last::OwnLineComment | Last::Directive
            );
        if first_on_line {
            self.start_line(self.blank_line_allowed(next_sig), 0);
            self.last = Last::Directive;
        } else {
            self.out.push(' ');
            self.last = Last::TrailingComment;
        }
        self.out.push_str(spelling);
        self.newlines = 0;
    }

    /// Copies the significant tokens `region` and everything between them
    /// as written. When the region starts its source line, the line's
    /// indentation is part of the region.
    fn verbatim(&mut self, tokens: &[Token], sig: &[u32], region: Range<u32>, first: usize) {
        let first_on_line = self.newlines > 0 || self.last == Last::Nothing;
        let from = if first_on_line {
            if !self.out.is_empty() {
                self.out.push_str(self.newline);
                let between_items = matches!(
                    self.layout.breaks[region.start as usize],
                    Break::Line {
                        between_items: true,
                        ..
                    }
                );
                if between_items && self.newlines >= 2 {
                    self.out.push_str(self.newline);
                }
            }
            self.line_start
        } else {
            self.separator(self.layout.breaks[region.start as usize]);
            first
        };
        let base = self.out.len() as u32;
        for &token in &sig[region.start as usize..region.end as usize] {
            self.sig_starts
                .push(base + tokens[token as usize].start - from as u32);
        }
        let last = tokens[sig[region.end as usize - 1] as usize];
        self.out.push_str(&self.text[from..last.end() as usize]);
    }
}
