//! Directive lines: `#define`, `#include`, the `#if` family and the rest.

use raykit_diagnostics::Diagnostic;
use raykit_lexer::{lex, TokenKind};
use raykit_span::{FileId, SourceText, Span};

use crate::expand::Mode;
use crate::files::{Lexeme, Lookup};
use crate::macros::{BodyToken, Macro};
use crate::{is_name_like, scan, Include, MacroDef, Preprocessor, Problem, Tok};

/// One open `#if` group.
pub(crate) struct Conditional {
    /// The line that opened the group.
    pub directive: Span,
    state: GroupState,
    /// The `#else` line, once seen.
    else_line: Option<Span>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum GroupState {
    /// In the branch being taken.
    Taking,
    /// No branch taken yet; looking for a true `#elif` or an `#else`.
    Seeking,
    /// A branch was taken; the rest of the group is skipped.
    Done,
    /// The whole group lies in skipped text.
    Dead,
}

/// A directive line, read as C tokens.
pub(crate) struct Line {
    pub file: FileId,
    pub text: SourceText,
    /// The whole line, `#` included.
    pub span: Span,
    /// The tokens after `#`; the first is the directive's name.
    pub tokens: Vec<Tok>,
}

impl Line {
    pub fn text_of(&self, tok: Tok) -> &str {
        &self.text[tok.span.range()]
    }

    /// The raw text from the end of `tok` to the end of the line.
    fn rest_after(&self, tok: Tok) -> &str {
        &self.text[tok.span.end as usize..self.span.end as usize]
    }
}

const DIRECTIVES: &str = "#include, #define, #undef, #if, #ifdef, #ifndef, #elif, #else, #endif, #error, #warning, #pragma and #line";

impl Preprocessor<'_> {
    /// Carries out the directive that starts at `lexeme`. The directive's
    /// logical line (continuations, comments running over line ends) is
    /// found here, and the file is read on after it.
    pub(crate) fn directive(&mut self, lexeme: Lexeme) {
        let Some(frame) = self.frames.last_mut() else {
            return;
        };
        let file = frame.file;
        let text = frame.text.clone();
        let (end, open_comment) = scan::directive_end(&text, lexeme.start as usize);
        frame.lexed_to = end as u32;
        frame.at_line_start = false;
        let skipping = frame.skipping;
        let first_in_file = !std::mem::replace(&mut frame.seen_anything, true);
        if let Some(at) = open_comment {
            self.report_unterminated_comment(file, at as u32);
        }
        if !lexeme.first_on_line {
            if !skipping {
                self.report(
                    Diagnostic::error(
                        "stray-hash",
                        Span::new(file, lexeme.start, lexeme.start + 1),
                        "`#` is not the first thing on its line, so this is no preprocessor directive",
                    )
                    .with_note("rayshade would reject the `#`; a directive must start its own line"),
                );
            }
            return;
        }
        let mut tokens = Vec::new();
        let body_start = lexeme.start as usize + 1;
        scan::scan(&text[body_start..end], body_start as u32, file, &mut tokens);
        let line = Line {
            file,
            span: Span::new(file, lexeme.start, end as u32),
            text,
            tokens,
        };
        // A lone `#` does nothing; `# 12 "file"` is a line marker, which
        // only renames lines and so changes nothing here.
        let Some(&first) = line.tokens.first() else {
            return;
        };
        if first.kind == TokenKind::Number {
            return;
        }
        let name = if first.kind == TokenKind::Name {
            line.text_of(first)
        } else {
            ""
        };
        let args = &line.tokens[1..];
        if skipping {
            // Skipped text obeys only the nesting of conditionals.
            match name {
                "if" | "ifdef" | "ifndef" => self.open_group(line.span, GroupState::Dead),
                "elif" => self.elif(&line, args),
                "else" => self.else_directive(&line, args),
                "endif" => self.endif(&line, args),
                _ => {}
            }
            return;
        }
        match name {
            "define" => self.define(&line, args),
            "undef" => self.undef(&line, args),
            "include" => self.include(&line, args),
            "if" => {
                let guard = if first_in_file {
                    guard_of_if(&line, args)
                } else {
                    None
                };
                let value = self.evaluate_condition(&line, args);
                self.remember_guard(guard);
                self.open_group(
                    line.span,
                    if value {
                        GroupState::Taking
                    } else {
                        GroupState::Seeking
                    },
                );
            }
            "ifdef" | "ifndef" => self.ifdef(&line, args, name == "ifndef", first_in_file),
            "elif" => self.elif(&line, args),
            "else" => self.else_directive(&line, args),
            "endif" => self.endif(&line, args),
            "error" | "warning" => self.message_directive(&line, first, name == "error"),
            // Accepted as cpp accepts them; nothing here depends on them.
            "pragma" | "line" | "ident" | "sccs" => {}
            _ => {
                let spelled = line.text_of(first);
                self.report(
                    Diagnostic::error(
                        "unknown-directive",
                        first.span,
                        format!("`#{spelled}` is not a preprocessor directive"),
                    )
                    .with_note(format!("the directives are {DIRECTIVES}")),
                );
            }
        }
    }

    fn define(&mut self, line: &Line, args: &[Tok]) {
        let Some(&name_tok) = args.first().filter(|tok| tok.kind == TokenKind::Name) else {
            let span = args.first().map_or(line.span, |tok| tok.span);
            self.report(Diagnostic::error(
                "bad-define",
                span,
                "`#define` needs a macro name first",
            ));
            return;
        };
        let name = line.text_of(name_tok);
        if name == "defined" {
            self.report(Diagnostic::error(
                "bad-define",
                name_tok.span,
                "`defined` is an operator of `#if` and cannot be a macro",
            ));
            return;
        }
        let mut rest = &args[1..];
        let mut params: Option<Vec<String>> = None;
        let mut body_start = name_tok.span.end;
        // A function-like macro has its `(` right after the name; with a
        // space between, the `(` begins an object-like body.
        if rest
            .first()
            .is_some_and(|tok| tok.kind == TokenKind::LParen && tok.span.start == name_tok.span.end)
        {
            match parse_params(line, rest, name) {
                Ok((list, close)) => {
                    body_start = rest[close].span.end;
                    rest = &rest[close + 1..];
                    params = Some(list);
                }
                Err(problem) => {
                    self.report(problem.into());
                    return;
                }
            }
        }
        let param_of = |text: &str| {
            params
                .iter()
                .flatten()
                .position(|param| param == text)
                .map_or(BodyToken::NOT_A_PARAM, |index| index as u32)
        };
        let mut directive_body: Vec<BodyToken> = rest
            .iter()
            .map(|tok| BodyToken {
                kind: tok.kind,
                span: tok.span,
                param: if tok.kind == TokenKind::Name {
                    param_of(line.text_of(*tok))
                } else {
                    BodyToken::NOT_A_PARAM
                },
            })
            .collect();
        let mut body = text_body(&line.text, line.file, body_start, line.span.end, param_of);
        let unsupported = rest
            .iter()
            .find(|tok| tok.kind == TokenKind::Error && matches!(line.text_of(**tok), "#" | "##"));
        if let Some(&operator) = unsupported {
            let what = if line.text_of(operator) == "##" {
                "token pasting with `##`"
            } else {
                "stringizing with `#`"
            };
            self.report(
                Diagnostic::error(
                    "unsupported-macro",
                    operator.span,
                    format!("{what} is not supported by raykit"),
                )
                .with_note(format!(
                    "rayshade scenes do not need it; `{name}` expands to nothing here"
                )),
            );
            body.clear();
            directive_body.clear();
        }
        self.warn_if_redefined(
            line,
            name,
            name_tok.span,
            params.as_deref(),
            &directive_body,
        );

        let arity = params.as_ref().map(Vec::len);
        let record = self.out.macros.len();
        self.out.macros.push(MacroDef {
            name: name.to_string(),
            name_span: name_tok.span,
            params,
            directive: line.span,
        });
        let slot = self.macros.slot_or_insert(name);
        let uses = |body: &[BodyToken]| {
            let mut used = vec![false; arity.unwrap_or(0)];
            for b in body {
                if let Some(flag) = used.get_mut(b.param as usize) {
                    *flag = true;
                }
            }
            used
        };
        self.macros.define(Macro {
            record,
            name_span: name_tok.span,
            arity,
            used_in_body: uses(&body),
            used_in_directive_body: uses(&directive_body),
            body,
            directive_body,
            slot,
            size_memo: None,
        });
    }

    /// cpp allows a macro to be defined again only with the same body.
    fn warn_if_redefined(
        &mut self,
        line: &Line,
        name: &str,
        name_span: Span,
        params: Option<&[String]>,
        directive_body: &[BodyToken],
    ) {
        let Some(old) = self.macros.current(name) else {
            return;
        };
        let old = &self.macros.defs[old as usize];
        let old_params = self.out.macros[old.record].params.as_deref();
        let same = old_params == params
            && old.directive_body.len() == directive_body.len()
            && old
                .directive_body
                .iter()
                .zip(directive_body)
                .all(|(a, b)| self.db.text(a.span) == &line.text[b.span.range()]);
        if !same {
            let previous = old.name_span;
            self.report(
                Diagnostic::warning(
                    "macro-redefined",
                    name_span,
                    format!("macro `{name}` is defined again with a different body; the new one counts from here"),
                )
                .with_related(previous, "the previous definition"),
            );
        }
    }

    fn undef(&mut self, line: &Line, args: &[Tok]) {
        let Some(name) = self.macro_name_operand(line, args, "#undef") else {
            return;
        };
        self.macros.undefine(name);
        self.warn_extra_tokens("#undef", &args[1..]);
    }

    /// The macro name a directive expects as its first operand.
    fn macro_name_operand<'l>(
        &mut self,
        line: &'l Line,
        args: &[Tok],
        directive: &str,
    ) -> Option<&'l str> {
        match args.first() {
            Some(&tok) if tok.kind == TokenKind::Name => Some(line.text_of(tok)),
            other => {
                let span = other.map_or(line.span, |tok| tok.span);
                self.report(Diagnostic::error(
                    "bad-directive",
                    span,
                    format!("`{directive}` needs a macro name"),
                ));
                None
            }
        }
    }

    fn warn_extra_tokens(&mut self, directive: &str, extra: &[Tok]) {
        let (Some(first), Some(last)) = (extra.first(), extra.last()) else {
            return;
        };
        self.report(Diagnostic::warning(
            "extra-tokens",
            first.span.join(last.span),
            format!("this text after `{directive}` is ignored"),
        ));
    }

    fn include(&mut self, line: &Line, args: &[Tok]) {
        let Some(&first) = args.first() else {
            self.report(Diagnostic::error(
                "include-syntax",
                line.span,
                "`#include` needs a file name: `#include \"file\"` or `#include <file>`",
            ));
            return;
        };
        let first_text = line.text_of(first);
        let (requested, angled, path_span) = if first_text.starts_with('"') {
            if first_text.len() < 2 || !first_text.ends_with('"') {
                self.report(Diagnostic::error(
                    "include-syntax",
                    first.span,
                    "the file name has no closing `\"`",
                ));
                return;
            }
            self.warn_extra_tokens("#include", &args[1..]);
            let path_span = Span::new(line.file, first.span.start + 1, first.span.end - 1);
            (
                first_text[1..first_text.len() - 1].to_string(),
                false,
                path_span,
            )
        } else if first_text.starts_with('<') {
            let raw = &line.text[first.span.start as usize..line.span.end as usize];
            let Some(close) = raw.find('>') else {
                self.report(Diagnostic::error(
                    "include-syntax",
                    first.span,
                    "the file name has no closing `>`",
                ));
                return;
            };
            let after = first.span.start + close as u32 + 1;
            let extra_from = args
                .iter()
                .position(|tok| tok.span.start >= after)
                .unwrap_or(args.len());
            self.warn_extra_tokens("#include", &args[extra_from..]);
            let path_span = Span::new(line.file, first.span.start + 1, after - 1);
            (raw[1..close].to_string(), true, path_span)
        } else {
            let path_span = first.span.join(args[args.len() - 1].span);
            match self.include_name_from_macros(args) {
                Some((requested, angled)) => (requested, angled, path_span),
                None => {
                    self.report(Diagnostic::error(
                        "include-syntax",
                        path_span,
                        "`#include` needs a file name: `#include \"file\"` or `#include <file>`",
                    ));
                    return;
                }
            }
        };
        if requested.is_empty() {
            self.report(Diagnostic::error(
                "include-syntax",
                path_span,
                "the file name is empty",
            ));
            return;
        }
        self.open_include(line, requested, angled, path_span);
    }

    /// `#include NAME`: the macros must spell `"file"` or `<file>`.
    fn include_name_from_macros(&mut self, args: &[Tok]) -> Option<(String, bool)> {
        let expanded = self.expand_directive_tokens(args.to_vec());
        let mut spelled = String::new();
        let mut previous: Option<Span> = None;
        for tok in &expanded {
            if previous.is_some_and(|p| p.file != tok.span.file || p.end != tok.span.start) {
                spelled.push(' ');
            }
            spelled.push_str(self.db.text(tok.span));
            previous = Some(tok.span);
        }
        let inner = |open: char, close: char| {
            (spelled.len() >= 2 && spelled.starts_with(open) && spelled.ends_with(close))
                .then(|| spelled[1..spelled.len() - 1].to_string())
        };
        if let Some(quoted) = inner('"', '"') {
            Some((quoted, false))
        } else {
            inner('<', '>').map(|angled| (angled, true))
        }
    }

    fn open_include(&mut self, line: &Line, requested: String, angled: bool, path_span: Span) {
        let index = self.out.includes.len();
        self.out.includes.push(Include {
            directive: line.span,
            path_span,
            requested: requested.clone(),
            resolved: None,
        });
        match self.find_include(&requested, angled, line.file) {
            Lookup::Found { file, newly_loaded } => {
                if let Some(open_at) = self.frames.iter().position(|frame| frame.file == file) {
                    let guarded = self.frames[open_at]
                        .guard
                        .as_deref()
                        .is_some_and(|guard| self.macros.is_defined(guard));
                    if !guarded {
                        self.report_include_cycle(path_span, open_at, file);
                        return;
                    }
                }
                let limit = self.options.limits.max_include_depth;
                if self.frames.len() > limit {
                    self.report(Diagnostic::error(
                        "include-depth",
                        path_span,
                        format!("includes nest more than {limit} deep (the include-depth limit); `{requested}` is not read"),
                    ));
                    return;
                }
                self.out.includes[index].resolved = Some(file);
                self.first_inclusion.entry(file).or_insert(index);
                self.push_frame(file, Some(index));
                if newly_loaded {
                    self.warn_invalid_utf8(file);
                }
            }
            Lookup::NotFound { tried } => {
                let mut diagnostic = Diagnostic::error(
                    "include-not-found",
                    path_span,
                    format!("cannot find the included file `{requested}`"),
                );
                if tried.is_empty() {
                    diagnostic = diagnostic
                        .with_note("there was nowhere to look: this file has no directory and no -I directory was given");
                }
                for path in tried {
                    diagnostic = diagnostic.with_note(format!("looked for {}", path.display()));
                }
                self.report(diagnostic);
            }
            Lookup::Unreadable { path, error } => {
                self.report(Diagnostic::error(
                    "include-unreadable",
                    path_span,
                    format!("cannot read {}: {error}", path.display()),
                ));
            }
            Lookup::TooLarge { path, size } => {
                let message = self.too_large(&path, size);
                self.report(Diagnostic::error("file-too-large", path_span, message));
            }
        }
    }

    fn report_include_cycle(&mut self, path_span: Span, open_at: usize, file: FileId) {
        let chain: Vec<&str> = self.frames[open_at..]
            .iter()
            .map(|frame| self.db.get(frame.file).name.as_str())
            .chain(std::iter::once(self.db.get(file).name.as_str()))
            .collect();
        let message = format!(
            "`{}` includes itself: {}",
            self.db.get(file).name,
            chain.join(" → ")
        );
        self.report(
            Diagnostic::error("include-cycle", path_span, message)
                .with_note("the include is not followed; an include guard (`#ifndef X` / `#define X` ... `#endif`) makes a repeated include harmless"),
        );
    }

    fn ifdef(&mut self, line: &Line, args: &[Tok], negate: bool, first_in_file: bool) {
        let directive = if negate { "#ifndef" } else { "#ifdef" };
        let Some(name) = self.macro_name_operand(line, args, directive) else {
            self.open_group(line.span, GroupState::Seeking);
            return;
        };
        let defined = self.macros.is_defined(name);
        if negate && first_in_file {
            self.remember_guard(Some(name.into()));
        }
        self.warn_extra_tokens(directive, &args[1..]);
        let taking = defined != negate;
        self.open_group(
            line.span,
            if taking {
                GroupState::Taking
            } else {
                GroupState::Seeking
            },
        );
    }

    fn remember_guard(&mut self, guard: Option<Box<str>>) {
        if let (Some(guard), Some(frame)) = (guard, self.frames.last_mut()) {
            frame.guard = Some(guard);
        }
    }

    fn elif(&mut self, line: &Line, args: &[Tok]) {
        let Some(group) = self
            .frames
            .last()
            .and_then(|frame| frame.conditionals.last())
        else {
            self.report_unmatched(line, "#elif");
            return;
        };
        let (state, else_line) = (group.state, group.else_line);
        if let Some(else_line) = else_line {
            self.report(
                Diagnostic::error(
                    "else-after-else",
                    line.span,
                    "`#elif` after `#else` in the same conditional",
                )
                .with_related(else_line, "the `#else`"),
            );
        }
        let next = match state {
            GroupState::Taking => GroupState::Done,
            GroupState::Seeking if else_line.is_none() && self.evaluate_condition(line, args) => {
                GroupState::Taking
            }
            other => other,
        };
        self.set_group_state(next);
    }

    fn else_directive(&mut self, line: &Line, args: &[Tok]) {
        let Some(group) = self
            .frames
            .last()
            .and_then(|frame| frame.conditionals.last())
        else {
            self.report_unmatched(line, "#else");
            return;
        };
        let (state, previous_else) = (group.state, group.else_line);
        if let Some(previous) = previous_else {
            self.report(
                Diagnostic::error(
                    "else-after-else",
                    line.span,
                    "a second `#else` in the same conditional",
                )
                .with_related(previous, "the first `#else`"),
            );
            self.set_group_state(GroupState::Done);
            return;
        }
        if let Some(group) = self
            .frames
            .last_mut()
            .and_then(|frame| frame.conditionals.last_mut())
        {
            group.else_line = Some(line.span);
        }
        let next = match state {
            GroupState::Taking => GroupState::Done,
            GroupState::Seeking => GroupState::Taking,
            other => other,
        };
        self.set_group_state(next);
        if state != GroupState::Dead {
            self.warn_extra_tokens("#else", args);
        }
    }

    fn endif(&mut self, line: &Line, args: &[Tok]) {
        let Some(frame) = self.frames.last_mut() else {
            return;
        };
        let Some(group) = frame.conditionals.pop() else {
            self.report_unmatched(line, "#endif");
            return;
        };
        self.update_skipping();
        if group.state != GroupState::Dead {
            self.warn_extra_tokens("#endif", args);
        }
    }

    fn report_unmatched(&mut self, line: &Line, directive: &str) {
        self.report(Diagnostic::error(
            "unmatched-conditional",
            line.span,
            format!("`{directive}` without an `#if` before it in this file"),
        ));
    }

    fn open_group(&mut self, directive: Span, state: GroupState) {
        let Some(frame) = self.frames.last_mut() else {
            return;
        };
        frame.conditionals.push(Conditional {
            directive,
            state,
            else_line: None,
        });
        self.update_skipping();
    }

    fn set_group_state(&mut self, state: GroupState) {
        if let Some(group) = self
            .frames
            .last_mut()
            .and_then(|frame| frame.conditionals.last_mut())
        {
            group.state = state;
        }
        self.update_skipping();
    }

    fn update_skipping(&mut self) {
        if let Some(frame) = self.frames.last_mut() {
            frame.skipping = frame
                .conditionals
                .last()
                .is_some_and(|group| group.state != GroupState::Taking);
        }
    }

    fn message_directive(&mut self, line: &Line, name: Tok, is_error: bool) {
        let text = line.rest_after(name).trim();
        let (code, what) = if is_error {
            ("error-directive", "#error")
        } else {
            ("warning-directive", "#warning")
        };
        let message = if text.is_empty() {
            format!("`{what}` in the scene")
        } else {
            text.to_string()
        };
        let diagnostic = if is_error {
            Diagnostic::error(code, line.span, message)
        } else {
            Diagnostic::warning(code, line.span, message)
        };
        self.report(diagnostic.with_label(format!("`{what}`")));
    }

    /// Expands tokens of a directive line with the C spelling of macros.
    pub(crate) fn expand_directive_tokens(&mut self, tokens: Vec<Tok>) -> Vec<Tok> {
        let saved = std::mem::replace(&mut self.mode, Mode::Directive);
        let out = self.expand_isolated(tokens);
        self.mode = saved;
        out
    }
}

/// Reads `(a, b)` after a macro name; gives the names and the index of `)`.
fn parse_params(
    line: &Line,
    tokens: &[Tok],
    macro_name: &str,
) -> Result<(Vec<String>, usize), Problem> {
    let mut params: Vec<String> = Vec::new();
    let mut index = 1;
    let mut expect_name = true;
    loop {
        let Some(&tok) = tokens.get(index) else {
            let at = tokens.last().map_or(line.span, |tok| tok.span);
            return Err(Problem::new(
                "bad-define",
                at,
                format!("the parameter list of `{macro_name}` has no closing `)`"),
            ));
        };
        let text = line.text_of(tok);
        match tok.kind {
            TokenKind::RParen if !expect_name || params.is_empty() => return Ok((params, index)),
            TokenKind::Comma if !expect_name => expect_name = true,
            TokenKind::Name if expect_name => {
                if params.iter().any(|param| param == text) {
                    return Err(Problem::new(
                        "bad-define",
                        tok.span,
                        format!("the parameter `{text}` appears twice"),
                    ));
                }
                params.push(text.to_string());
                expect_name = false;
            }
            _ if text == "..." => {
                return Err(Problem::new(
                    "bad-define",
                    tok.span,
                    "variadic macros (`...`) are not supported by raykit",
                ))
            }
            _ => {
                let wanted = if expect_name {
                    "a parameter name"
                } else {
                    "`,` or `)`"
                };
                return Err(Problem::new(
                    "bad-define",
                    tok.span,
                    format!(
                        "expected {wanted} in the parameters of `{macro_name}`, found `{text}`"
                    ),
                ));
            }
        }
        index += 1;
    }
}

/// A macro body as rayshade tokens, lexed in place so spans stay real.
fn text_body(
    text: &str,
    file: FileId,
    start: u32,
    end: u32,
    param_of: impl Fn(&str) -> u32,
) -> Vec<BodyToken> {
    let mut body = Vec::new();
    let mut tokens = lex(&text[start as usize..end as usize], start).peekable();
    while let Some(token) = tokens.next() {
        let spelled = &text[token.range()];
        match token.kind {
            kind if kind.is_trivia() => {}
            // Only `#` makes one here, and that is reported already.
            TokenKind::Directive => {}
            // A line continuation.
            TokenKind::Error
                if spelled == "\\"
                    && tokens
                        .peek()
                        .is_some_and(|next| next.kind == TokenKind::Newline) => {}
            kind => body.push(BodyToken {
                kind,
                span: Span::new(file, token.start, token.end()),
                param: if is_name_like(kind) {
                    param_of(spelled)
                } else {
                    BodyToken::NOT_A_PARAM
                },
            }),
        }
    }
    body
}

/// The guard macro of `#if !defined(X)` or `#if !defined X`.
fn guard_of_if(line: &Line, args: &[Tok]) -> Option<Box<str>> {
    let spelled: Vec<&str> = args.iter().map(|tok| line.text_of(*tok)).collect();
    let name = match spelled.as_slice() {
        ["!", "defined", "(", name, ")"] | ["!", "defined", name] => *name,
        _ => return None,
    };
    let is_identifier = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
    is_identifier.then(|| name.into())
}
