//! Macro expansion, the way cpp does it: a macro's output is pushed as a
//! context and rescanned together with what follows it; while a context is
//! live its macro is disabled, and a disabled name met there is painted so
//! it stays unexpanded for good (this is why `#define a a` terminates).
//! Arguments are expanded on their own before they are substituted.

use raykit_diagnostics::Diagnostic;
use raykit_lexer::TokenKind;
use raykit_span::Span;

use crate::macros::{BodyToken, Slot};
use crate::{is_name_like, Expansion, ExpansionId, Preprocessor, Tok};

/// Which spelling of macro bodies expansion uses.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Mode {
    /// Rayshade tokens, for scene text.
    Text,
    /// C tokens, for `#if` and `#include` lines.
    Directive,
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Item {
    Token(Tok),
    /// The end of the file being read, or of an isolated expansion's
    /// tokens. Reading on after it is harmless: it comes again, or the
    /// including file goes on.
    End,
}

/// Tokens waiting to be rescanned.
pub(crate) struct Context {
    tokens: Vec<Tok>,
    pos: usize,
    /// The macro disabled while this context is live; None for tokens that
    /// were only given back (a failed call's arguments, an argument).
    slot: Option<u32>,
}

/// A macro call as read: `raw` runs from `(` to `)` inclusive and each
/// argument is a range of it.
struct Call {
    raw: Vec<Tok>,
    args: Vec<(usize, usize)>,
    close: Tok,
}

/// Buffers kept for reuse, and the largest kept.
const SPARE_BUFFERS: usize = 32;
const SPARE_CAPACITY: usize = 1 << 16;

impl Preprocessor<'_> {
    /// The next token to consider: read ahead, from the innermost live
    /// context, or from the file.
    pub(crate) fn next_item(&mut self) -> Item {
        if self.stopped {
            return Item::End;
        }
        if let Some(tok) = self.pushback.take() {
            return Item::Token(tok);
        }
        while self.contexts.len() > self.floor {
            let Some(context) = self.contexts.last_mut() else {
                break;
            };
            if let Some(&tok) = context.tokens.get(context.pos) {
                context.pos += 1;
                return Item::Token(tok);
            }
            self.pop_context();
        }
        if self.isolation > 0 {
            Item::End
        } else {
            self.next_file_item()
        }
    }

    /// Pops the contexts that have nothing left to read, as reading on
    /// would; true when none is left.
    pub(crate) fn drop_finished_contexts(&mut self) -> bool {
        while self.contexts.len() > self.floor {
            let Some(context) = self.contexts.last() else {
                break;
            };
            if context.pos < context.tokens.len() {
                return false;
            }
            self.pop_context();
        }
        self.contexts.is_empty()
    }

    /// Expands `tok` if it is an enabled macro (its output then waits in a
    /// new context and None is returned); otherwise hands it back.
    pub(crate) fn expand_or_keep(&mut self, mut tok: Tok) -> Option<Tok> {
        if tok.painted || !is_name_like(tok.kind) {
            return Some(tok);
        }
        let Some(slot) = self.macros.slot(self.db.text(tok.span)) else {
            return Some(tok);
        };
        let Slot { current, active } = self.macros.slots[slot as usize];
        let Some(def) = current else { return Some(tok) };
        if active > 0 {
            tok.painted = true;
            return Some(tok);
        }
        if self.contexts.len() >= self.options.limits.max_expansion_depth {
            self.report_depth_limit(tok);
            return Some(tok);
        }
        match self.macros.defs[def as usize].arity {
            None => {
                self.expand_object(tok, def);
                None
            }
            Some(arity) => self.expand_function(tok, def, arity),
        }
    }

    /// Expands `tokens` on their own, as cpp does a macro argument or an
    /// `#if` line: a call cannot reach past their end.
    pub(crate) fn expand_isolated(&mut self, tokens: Vec<Tok>) -> Vec<Tok> {
        let saved_floor = std::mem::replace(&mut self.floor, self.contexts.len());
        let saved_pushback = self.pushback.take();
        self.isolation += 1;
        self.push_context(tokens, None);
        let mut out = self.take_buffer();
        while let Item::Token(tok) = self.next_item() {
            if let Some(tok) = self.expand_or_keep(tok) {
                out.push(tok);
            }
        }
        // Only a stop leaves contexts behind.
        while self.contexts.len() > self.floor {
            self.pop_context();
        }
        self.isolation -= 1;
        self.floor = saved_floor;
        self.pushback = saved_pushback;
        out
    }

    fn expand_object(&mut self, name: Tok, def: u32) {
        let limit = self.options.limits.max_expanded_tokens;
        let budget = match self.mode {
            Mode::Text => limit.saturating_sub(self.made()),
            Mode::Directive => limit,
        };
        // Catches "billion laughs" before any of it is built.
        if self.expansion_size(def, 0) > budget as u64 {
            let span = self.visible_span(name.span, name.expansion);
            self.report_token_limit(span);
            return;
        }
        let Some(id) = self.record_expansion(def, name, name.span) else {
            return;
        };
        let mut tokens = self.take_buffer();
        let definition = &self.macros.defs[def as usize];
        let body = match self.mode {
            Mode::Text => &definition.body,
            Mode::Directive => &definition.directive_body,
        };
        tokens.extend(body.iter().map(|b| Tok {
            kind: b.kind,
            painted: false,
            span: b.span,
            expansion: id,
        }));
        let slot = definition.slot;
        self.push_expansion(tokens, slot);
    }

    fn expand_function(&mut self, name: Tok, def: u32, arity: usize) -> Option<Tok> {
        // Only a following `(` makes a call; anything else is left alone.
        let open = match self.next_item() {
            Item::Token(tok) if tok.kind == TokenKind::LParen => tok,
            Item::Token(tok) => {
                self.pushback = Some(tok);
                return Some(name);
            }
            Item::End => return Some(name),
        };
        let Some(call) = self.collect_call(name, open, def) else {
            return Some(name);
        };
        let given = call.args.len();
        let empty_call = given == 1 && call.args[0].0 == call.args[0].1;
        if given != arity && !(arity == 0 && empty_call) {
            self.report_argument_count(name, &call, def, arity);
            self.push_context(call.raw, None);
            return Some(name);
        }
        let site = self.use_span(name, call.close);
        let id = self.record_expansion(def, name, site)?;
        let mut raw = call.raw;
        for tok in &mut raw {
            if self.belongs_to(tok.expansion, id) {
                tok.expansion = id;
            }
        }
        let mut expanded: Vec<Vec<Tok>> = Vec::with_capacity(arity);
        for (index, &(start, end)) in call.args.iter().enumerate().take(arity) {
            let definition = &self.macros.defs[def as usize];
            let used = match self.mode {
                Mode::Text => definition.used_in_body[index],
                Mode::Directive => definition.used_in_directive_body[index],
            };
            let mut argument = self.take_buffer();
            if used {
                argument.extend_from_slice(&raw[start..end]);
                argument = self.expand_isolated(argument);
            }
            expanded.push(argument);
        }
        self.recycle(raw);
        if self.stopped {
            return None;
        }
        let mut tokens = self.take_buffer();
        let definition = &self.macros.defs[def as usize];
        let body = match self.mode {
            Mode::Text => &definition.body,
            Mode::Directive => &definition.directive_body,
        };
        for b in body {
            if b.param == BodyToken::NOT_A_PARAM {
                tokens.push(Tok {
                    kind: b.kind,
                    painted: false,
                    span: b.span,
                    expansion: id,
                });
            } else if let Some(argument) = expanded.get(b.param as usize) {
                tokens.extend_from_slice(argument);
            }
        }
        let slot = definition.slot;
        for argument in expanded {
            self.recycle(argument);
        }
        self.push_expansion(tokens, slot);
        None
    }

    /// Reads a call's arguments after its `(`: split at commas outside
    /// parentheses. If input ends first, the tokens are given back.
    fn collect_call(&mut self, name: Tok, open: Tok, def: u32) -> Option<Call> {
        let mut raw = self.take_buffer();
        raw.push(open);
        let mut args = Vec::new();
        let mut arg_start = 1;
        let mut depth = 0usize;
        while let Item::Token(mut tok) = self.next_item() {
            // Painted now, while the context it came from is still live: by
            // the time the arguments are expanded, that context may be gone.
            if is_name_like(tok.kind) && !tok.painted {
                let slot = self.macros.slot(self.db.text(tok.span));
                tok.painted = slot.is_some_and(|slot| self.macros.slots[slot as usize].active > 0);
            }
            match tok.kind {
                TokenKind::LParen => depth += 1,
                TokenKind::RParen if depth == 0 => {
                    args.push((arg_start, raw.len()));
                    raw.push(tok);
                    return Some(Call {
                        raw,
                        args,
                        close: tok,
                    });
                }
                TokenKind::RParen => depth -= 1,
                TokenKind::Comma if depth == 0 => {
                    args.push((arg_start, raw.len()));
                    arg_start = raw.len() + 1;
                }
                _ => {}
            }
            raw.push(tok);
        }
        if !self.stopped {
            let macro_name = self.db.text(name.span).to_string();
            let span = self.visible_span(name.span, name.expansion);
            let definition = self.macros.defs[def as usize].name_span;
            self.report(
                Diagnostic::error(
                    "unterminated-macro-call",
                    span,
                    format!(
                        "the arguments of macro `{macro_name}` are never closed: `)` is missing"
                    ),
                )
                .with_related(definition, format!("`{macro_name}` is defined here")),
            );
        }
        // Nothing read is lost: the tokens are rescanned as ordinary text.
        self.push_context(raw, None);
        None
    }

    fn report_argument_count(&mut self, name: Tok, call: &Call, def: u32, arity: usize) {
        let macro_name = self.db.text(name.span).to_string();
        let span = self.visible_span(self.use_span(name, call.close), name.expansion);
        let given = call.args.len();
        let takes = match arity {
            1 => "1 argument".to_string(),
            n => format!("{n} arguments"),
        };
        let was = match given {
            1 => "1 was".to_string(),
            n => format!("{n} were"),
        };
        let definition = self.macros.defs[def as usize].name_span;
        self.report(
            Diagnostic::error(
                "macro-arguments",
                span,
                format!("macro `{macro_name}` takes {takes}, but {was} given"),
            )
            .with_related(definition, format!("`{macro_name}` is defined here")),
        );
    }

    fn report_depth_limit(&mut self, name: Tok) {
        if self.depth_limit_reported {
            return;
        }
        self.depth_limit_reported = true;
        let limit = self.options.limits.max_expansion_depth;
        let span = self.visible_span(name.span, name.expansion);
        let macro_name = self.db.text(name.span).to_string();
        self.report(Diagnostic::error(
            "expansion-depth",
            span,
            format!(
                "macro expansions nest more than {limit} deep, the most raykit follows; `{macro_name}` is left unexpanded"
            ),
        ));
    }

    /// The span of a whole call, `F(...)`, when its ends are written side
    /// by side; otherwise just the name.
    fn use_span(&self, name: Tok, close: Tok) -> Span {
        let end = if close.expansion == name.expansion {
            close.span
        } else if name.expansion.is_none() {
            self.visible_span(close.span, close.expansion)
        } else {
            return name.span;
        };
        if end.file == name.span.file && end.end >= name.span.start {
            Span::new(name.span.file, name.span.start, end.end)
        } else {
            name.span
        }
    }

    /// Whether a token from `expansion` sits where expansion `of` was used,
    /// so that substituting it into `of` makes it part of `of`'s output.
    fn belongs_to(&self, expansion: ExpansionId, of: ExpansionId) -> bool {
        if expansion.is_none() {
            return true;
        }
        let mut current = of;
        while let Some(index) = current.index() {
            let Some(step) = self.out.expansions.get(index) else {
                return false;
            };
            if step.parent == expansion {
                return true;
            }
            current = step.parent;
            if current.index().is_some_and(|parent| parent >= index) {
                return false;
            }
        }
        false
    }

    fn record_expansion(&mut self, def: u32, name: Tok, site: Span) -> Option<ExpansionId> {
        if self.out.expansions.len() >= ExpansionId::NONE.0 as usize {
            let span = self.visible_span(name.span, name.expansion);
            self.report_token_limit(span);
            return None;
        }
        let definition = &self.macros.defs[def as usize];
        let id = ExpansionId(self.out.expansions.len() as u32);
        self.out.expansions.push(Expansion {
            macro_name: self.out.macros[definition.record].name.clone(),
            site,
            definition: definition.name_span,
            parent: name.expansion,
        });
        Some(id)
    }

    /// Pushes a macro's output, charging it to the substitution budget.
    fn push_expansion(&mut self, tokens: Vec<Tok>, slot: u32) {
        self.substituted = self.substituted.saturating_add(tokens.len());
        if self.substituted > self.options.limits.max_expanded_tokens {
            let span = tokens.first().map_or(Span::default(), |tok| {
                self.visible_span(tok.span, tok.expansion)
            });
            self.report_token_limit(span);
            return;
        }
        self.push_context(tokens, Some(slot));
    }

    fn push_context(&mut self, tokens: Vec<Tok>, slot: Option<u32>) {
        if let Some(slot) = slot {
            self.macros.slots[slot as usize].active += 1;
        }
        self.contexts.push(Context {
            tokens,
            pos: 0,
            slot,
        });
    }

    fn pop_context(&mut self) {
        let Some(context) = self.contexts.pop() else {
            return;
        };
        if let Some(slot) = context.slot {
            self.macros.slots[slot as usize].active -= 1;
        }
        self.recycle(context.tokens);
    }

    fn take_buffer(&mut self) -> Vec<Tok> {
        self.spare_buffers.pop().unwrap_or_default()
    }

    fn recycle(&mut self, mut buffer: Vec<Tok>) {
        if self.spare_buffers.len() < SPARE_BUFFERS && buffer.capacity() <= SPARE_CAPACITY {
            buffer.clear();
            self.spare_buffers.push(buffer);
        }
    }

    /// How many tokens an object-like macro's full expansion has, counting
    /// each function-like call inside it as one token: the cheap, early
    /// estimate of runaway growth. Memoised until the table changes.
    fn expansion_size(&mut self, def: u32, depth: usize) -> u64 {
        let generation = self.macros.generation;
        let definition = &self.macros.defs[def as usize];
        if let Some((memo_generation, size)) = definition.size_memo {
            if memo_generation == generation {
                return size;
            }
        }
        let slot = definition.slot as usize;
        let enough = self.options.limits.max_expanded_tokens as u64 + 1;
        // Marked as being expanded, so that a cycle counts as one token.
        self.macros.slots[slot].active += 1;
        let mut total = 0u64;
        let mut index = 0;
        while let Some(&b) = self.macros.defs[def as usize].body.get(index) {
            index += 1;
            let mut size = 1;
            if is_name_like(b.kind) && depth < self.options.limits.max_expansion_depth {
                if let Some(inner_slot) = self.macros.slot(self.db.text(b.span)) {
                    let inner = self.macros.slots[inner_slot as usize];
                    if let (Some(inner_def), 0) = (inner.current, inner.active) {
                        if self.macros.defs[inner_def as usize].arity.is_none() {
                            size = self.expansion_size(inner_def, depth + 1);
                        }
                    }
                }
            }
            total = total.saturating_add(size);
            if total >= enough {
                break;
            }
        }
        self.macros.slots[slot].active -= 1;
        self.macros.defs[def as usize].size_memo = Some((generation, total));
        total
    }
}
