//! `#if` and `#elif` conditions: C integer arithmetic over intmax_t and
//! uintmax_t, after `defined` is answered and macros are expanded.

use raykit_lexer::TokenKind;
use raykit_span::Span;

use crate::directive::Line;
use crate::{Preprocessor, Problem, Tok};

/// Parentheses, unary operators and `?:` nested deeper than this are
/// refused, so a hostile condition cannot exhaust the stack.
const MAX_NESTING: usize = 256;

/// A C integer: its bits, and whether it is unsigned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Value {
    bits: u64,
    unsigned: bool,
}

impl Value {
    fn signed(value: i64) -> Value {
        Value {
            bits: value as u64,
            unsigned: false,
        }
    }

    fn truth(value: bool) -> Value {
        Value::signed(value as i64)
    }

    fn is_true(self) -> bool {
        self.bits != 0
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Op {
    Mul,
    Div,
    Rem,
    Add,
    Sub,
    Shl,
    Shr,
    Lt,
    Gt,
    Le,
    Ge,
    Eq,
    Ne,
    BitAnd,
    BitXor,
    BitOr,
    And,
    Or,
    Not,
    Complement,
}

impl Op {
    /// C's binding strength of a binary operator; None for unary-only ones.
    fn precedence(self) -> Option<u8> {
        Some(match self {
            Op::Mul | Op::Div | Op::Rem => 10,
            Op::Add | Op::Sub => 9,
            Op::Shl | Op::Shr => 8,
            Op::Lt | Op::Gt | Op::Le | Op::Ge => 7,
            Op::Eq | Op::Ne => 6,
            Op::BitAnd => 5,
            Op::BitXor => 4,
            Op::BitOr => 3,
            Op::And => 2,
            Op::Or => 1,
            Op::Not | Op::Complement => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum AtomKind {
    Value(Value),
    Op(Op),
    Open,
    Close,
    Question,
    Colon,
    Comma,
}

impl AtomKind {
    fn describe(self) -> &'static str {
        match self {
            AtomKind::Value(_) => "a number",
            AtomKind::Op(_) => "an operator",
            AtomKind::Open => "`(`",
            AtomKind::Close => "`)`",
            AtomKind::Question => "`?`",
            AtomKind::Colon => "`:`",
            AtomKind::Comma => "`,`",
        }
    }
}

/// A token of a condition, ready to evaluate. Its span is where the user
/// sees it.
#[derive(Clone, Copy, Debug)]
struct Atom {
    kind: AtomKind,
    span: Span,
}

fn bad(span: Span, message: impl Into<String>) -> Problem {
    Problem::new("bad-condition", span, message)
}

impl Preprocessor<'_> {
    /// The truth of an `#if`/`#elif` line; a broken condition is reported
    /// and counts as false, as in cpp.
    pub(crate) fn evaluate_condition(&mut self, line: &Line, tokens: &[Tok]) -> bool {
        let end = Span::new(line.file, line.span.end, line.span.end);
        let result = self
            .condition_atoms(tokens)
            .and_then(|atoms| Evaluator::new(&atoms, end, line.span).run());
        match result {
            Ok(value) => value,
            Err(problem) => {
                self.report(problem.into());
                false
            }
        }
    }

    /// Answers `defined` on the line as written, expands the macros between,
    /// and turns every token into an atom.
    fn condition_atoms(&mut self, tokens: &[Tok]) -> Result<Vec<Atom>, Problem> {
        let mut atoms = Vec::new();
        let mut pending = Vec::new();
        let mut i = 0;
        while i < tokens.len() {
            if self.is_defined_operator(tokens[i]) {
                self.expand_into_atoms(std::mem::take(&mut pending), &mut atoms)?;
                i += self.defined_operand(&tokens[i..], &mut atoms)?;
            } else {
                pending.push(tokens[i]);
                i += 1;
            }
        }
        self.expand_into_atoms(pending, &mut atoms)?;
        Ok(atoms)
    }

    fn expand_into_atoms(
        &mut self,
        tokens: Vec<Tok>,
        atoms: &mut Vec<Atom>,
    ) -> Result<(), Problem> {
        if tokens.is_empty() {
            return Ok(());
        }
        let expanded = self.expand_directive_tokens(tokens);
        let mut i = 0;
        while i < expanded.len() {
            // cpp also answers a `defined` that a macro produced.
            if self.is_defined_operator(expanded[i]) {
                i += self.defined_operand(&expanded[i..], atoms)?;
            } else {
                atoms.push(self.atom(expanded[i])?);
                i += 1;
            }
        }
        Ok(())
    }

    fn is_defined_operator(&self, tok: Tok) -> bool {
        tok.kind == TokenKind::Name && self.db.text(tok.span) == "defined"
    }

    /// `defined NAME` or `defined ( NAME )`; returns the tokens used.
    fn defined_operand(&self, tokens: &[Tok], atoms: &mut Vec<Atom>) -> Result<usize, Problem> {
        let operator = tokens[0];
        let kind_at = |i: usize| tokens.get(i).map(|tok| tok.kind);
        let (name, used, last) = match (kind_at(1), kind_at(2), kind_at(3)) {
            (Some(TokenKind::Name), _, _) => (tokens[1], 2, tokens[1]),
            (Some(TokenKind::LParen), Some(TokenKind::Name), Some(TokenKind::RParen)) => {
                (tokens[2], 4, tokens[3])
            }
            _ => {
                let span = self.visible_span(operator.span, operator.expansion);
                return Err(bad(
                    span,
                    "`defined` needs a macro name: `defined(NAME)` or `defined NAME`",
                ));
            }
        };
        let value = Value::truth(self.macros.is_defined(self.db.text(name.span)));
        let span = self
            .visible_span(operator.span, operator.expansion)
            .join(self.visible_span(last.span, last.expansion));
        atoms.push(Atom {
            kind: AtomKind::Value(value),
            span,
        });
        Ok(used)
    }

    fn atom(&self, tok: Tok) -> Result<Atom, Problem> {
        let span = self.visible_span(tok.span, tok.expansion);
        let text = self.db.text(tok.span);
        let kind = match tok.kind {
            // An identifier that is no macro counts as 0.
            TokenKind::Name => AtomKind::Value(Value::signed(0)),
            TokenKind::Number => {
                AtomKind::Value(parse_integer(text).map_err(|message| bad(span, message))?)
            }
            TokenKind::LParen => AtomKind::Open,
            TokenKind::RParen => AtomKind::Close,
            TokenKind::Comma => AtomKind::Comma,
            TokenKind::Plus => AtomKind::Op(Op::Add),
            TokenKind::Minus => AtomKind::Op(Op::Sub),
            TokenKind::Star => AtomKind::Op(Op::Mul),
            TokenKind::Slash => AtomKind::Op(Op::Div),
            TokenKind::Percent => AtomKind::Op(Op::Rem),
            TokenKind::Caret => AtomKind::Op(Op::BitXor),
            _ => match text {
                "<<" => AtomKind::Op(Op::Shl),
                ">>" => AtomKind::Op(Op::Shr),
                "<" => AtomKind::Op(Op::Lt),
                ">" => AtomKind::Op(Op::Gt),
                "<=" => AtomKind::Op(Op::Le),
                ">=" => AtomKind::Op(Op::Ge),
                "==" => AtomKind::Op(Op::Eq),
                "!=" => AtomKind::Op(Op::Ne),
                "&" => AtomKind::Op(Op::BitAnd),
                "|" => AtomKind::Op(Op::BitOr),
                "&&" => AtomKind::Op(Op::And),
                "||" => AtomKind::Op(Op::Or),
                "!" => AtomKind::Op(Op::Not),
                "~" => AtomKind::Op(Op::Complement),
                "?" => AtomKind::Question,
                ":" => AtomKind::Colon,
                "=" => {
                    return Err(bad(
                        span,
                        "`=` assigns, and cannot be used in `#if`; to compare, write `==`",
                    ))
                }
                _ if text.starts_with('\'') => {
                    AtomKind::Value(parse_character(text).map_err(|message| bad(span, message))?)
                }
                _ if text.starts_with('"') => {
                    return Err(bad(span, "a string cannot be used in `#if`"))
                }
                _ => {
                    return Err(bad(
                        span,
                        format!("`{text}` cannot be used in an `#if` condition"),
                    ))
                }
            },
        };
        Ok(Atom { kind, span })
    }
}

/// The value of a C integer literal: decimal, octal, hex or binary, with
/// `u` and `l` suffixes.
fn parse_integer(text: &str) -> Result<Value, String> {
    let lower = text.to_ascii_lowercase();
    let is_hex = lower.starts_with("0x");
    if lower.contains('.') || (!is_hex && lower.contains('e')) || (is_hex && lower.contains('p')) {
        return Err(format!(
            "`{text}` is a floating-point number; `#if` works only with integers"
        ));
    }
    let (digits, radix) = if is_hex {
        (&lower[2..], 16)
    } else if let Some(binary) = lower.strip_prefix("0b") {
        (binary, 2)
    } else if lower.len() > 1 && lower.starts_with('0') {
        (&lower[1..], 8)
    } else {
        (lower.as_str(), 10)
    };
    let suffix_at = digits.trim_end_matches(['u', 'l']).len();
    let (digits, suffix) = digits.split_at(suffix_at);
    let valid_suffix = matches!(suffix, "" | "u" | "l" | "ul" | "lu" | "ll" | "ull" | "llu");
    // `0u` and `0l` put their 0 in the suffix-stripped octal part.
    let digits = if digits.is_empty() && radix == 8 {
        "0"
    } else {
        digits
    };
    if !valid_suffix || digits.is_empty() {
        return Err(format!("`{text}` is not a valid integer"));
    }
    let value = u64::from_str_radix(digits, radix).map_err(|error| match error.kind() {
        std::num::IntErrorKind::PosOverflow => {
            format!("`{text}` is too large for `#if` (more than 64 bits)")
        }
        _ => format!("`{text}` is not a valid integer"),
    })?;
    Ok(Value {
        bits: value,
        unsigned: suffix.contains('u') || value > i64::MAX as u64,
    })
}

/// The value of a character literal such as `'a'` or `'\n'`.
fn parse_character(text: &str) -> Result<Value, String> {
    let inner = text
        .strip_prefix('\'')
        .and_then(|rest| rest.strip_suffix('\''))
        .filter(|inner| !inner.is_empty())
        .ok_or_else(|| format!("`{text}` is not a complete character literal"))?;
    let incomplete = || format!("`{text}` is not a complete character literal");
    let chars: Vec<char> = inner.chars().collect();
    let mut i = 0;
    let mut value: u64 = 0;
    while i < chars.len() {
        let c = chars[i];
        i += 1;
        let code = if c == '\\' {
            let escaped = *chars.get(i).ok_or_else(incomplete)?;
            i += 1;
            match escaped {
                'n' => 10,
                't' => 9,
                'r' => 13,
                'a' => 7,
                'b' => 8,
                'f' => 12,
                'v' => 11,
                '0'..='7' | 'x' => {
                    let (radix, most) = if escaped == 'x' {
                        (16, usize::MAX)
                    } else {
                        (8, 2)
                    };
                    let mut number = escaped.to_digit(8).map_or(0, u64::from);
                    let mut taken = 0;
                    while let Some(digit) = chars
                        .get(i)
                        .and_then(|d| d.to_digit(radix))
                        .filter(|_| taken < most)
                    {
                        number = number
                            .wrapping_mul(u64::from(radix))
                            .wrapping_add(u64::from(digit));
                        i += 1;
                        taken += 1;
                    }
                    number
                }
                other => u64::from(other as u32),
            }
        } else {
            u64::from(c as u32)
        };
        // Several characters combine as in GCC: each shifts the last left.
        value = (value << 8) | (code & 0xff);
    }
    Ok(Value::signed(value as i64))
}

struct Evaluator<'a> {
    atoms: &'a [Atom],
    pos: usize,
    depth: usize,
    /// An empty span at the end of the line, for "missing ..." errors.
    end: Span,
    line: Span,
}

impl<'a> Evaluator<'a> {
    fn new(atoms: &'a [Atom], end: Span, line: Span) -> Self {
        Evaluator {
            atoms,
            pos: 0,
            depth: 0,
            end,
            line,
        }
    }

    fn run(mut self) -> Result<bool, Problem> {
        if self.atoms.is_empty() {
            return Err(bad(self.line, "this conditional has no condition"));
        }
        let value = self.comma(true)?;
        if let Some(extra) = self.atoms.get(self.pos) {
            return Err(bad(
                extra.span,
                format!("unexpected {} in the condition", extra.kind.describe()),
            ));
        }
        Ok(value.is_true())
    }

    fn peek(&self) -> Option<AtomKind> {
        self.atoms.get(self.pos).map(|atom| atom.kind)
    }

    fn enter(&mut self, span: Span) -> Result<(), Problem> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(bad(
                span,
                format!("the condition nests more than {MAX_NESTING} deep"),
            ));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    /// `a, b`: evaluates both, yields `b`. `live` is false in operands that
    /// C would not evaluate, where division by zero is no error.
    fn comma(&mut self, live: bool) -> Result<Value, Problem> {
        let mut value = self.conditional(live)?;
        while self.peek() == Some(AtomKind::Comma) {
            self.pos += 1;
            value = self.conditional(live)?;
        }
        Ok(value)
    }

    fn conditional(&mut self, live: bool) -> Result<Value, Problem> {
        let condition = self.binary(1, live)?;
        let Some(question) = self
            .atoms
            .get(self.pos)
            .filter(|atom| atom.kind == AtomKind::Question)
        else {
            return Ok(condition);
        };
        let question = *question;
        self.pos += 1;
        self.enter(question.span)?;
        let take_first = condition.is_true();
        let first = self.comma(live && take_first)?;
        if self.peek() != Some(AtomKind::Colon) {
            return Err(bad(question.span, "this `?` has no matching `:`"));
        }
        self.pos += 1;
        let second = self.conditional(live && !take_first)?;
        self.leave();
        let chosen = if take_first { first } else { second };
        Ok(Value {
            bits: chosen.bits,
            unsigned: first.unsigned || second.unsigned,
        })
    }

    /// Binary operators by precedence climbing, all left-associative.
    fn binary(&mut self, min_precedence: u8, live: bool) -> Result<Value, Problem> {
        let mut left = self.unary(live)?;
        while let Some(&atom) = self.atoms.get(self.pos) {
            let AtomKind::Op(op) = atom.kind else { break };
            let Some(precedence) = op.precedence().filter(|&p| p >= min_precedence) else {
                break;
            };
            self.pos += 1;
            let right_live = match op {
                Op::And => live && left.is_true(),
                Op::Or => live && !left.is_true(),
                _ => live,
            };
            let right = self.binary(precedence + 1, right_live)?;
            left = apply(op, left, right, live, atom.span)?;
        }
        Ok(left)
    }

    fn unary(&mut self, live: bool) -> Result<Value, Problem> {
        let Some(&atom) = self.atoms.get(self.pos) else {
            return Err(bad(
                self.end,
                "the condition ends where a number was expected",
            ));
        };
        self.pos += 1;
        match atom.kind {
            AtomKind::Value(value) => Ok(value),
            AtomKind::Op(op @ (Op::Add | Op::Sub | Op::Not | Op::Complement)) => {
                self.enter(atom.span)?;
                let operand = self.unary(live)?;
                self.leave();
                Ok(match op {
                    Op::Sub => Value {
                        bits: operand.bits.wrapping_neg(),
                        ..operand
                    },
                    Op::Not => Value::truth(!operand.is_true()),
                    Op::Complement => Value {
                        bits: !operand.bits,
                        ..operand
                    },
                    _ => operand,
                })
            }
            AtomKind::Open => {
                self.enter(atom.span)?;
                let value = self.comma(live)?;
                if self.peek() != Some(AtomKind::Close) {
                    return Err(bad(atom.span, "this `(` is never closed"));
                }
                self.pos += 1;
                self.leave();
                Ok(value)
            }
            other => Err(bad(
                atom.span,
                format!("expected a number or `(`, found {}", other.describe()),
            )),
        }
    }
}

/// One binary operator, with C's usual arithmetic conversions: if either
/// side is unsigned, both are.
fn apply(op: Op, left: Value, right: Value, live: bool, span: Span) -> Result<Value, Problem> {
    let unsigned = left.unsigned || right.unsigned;
    let arithmetic = |bits: u64| Value { bits, unsigned };
    let less = |a: Value, b: Value| {
        if unsigned {
            a.bits < b.bits
        } else {
            (a.bits as i64) < (b.bits as i64)
        }
    };
    Ok(match op {
        Op::Mul => arithmetic(left.bits.wrapping_mul(right.bits)),
        Op::Div | Op::Rem => {
            if right.bits == 0 {
                if live {
                    let what = if op == Op::Div {
                        "division"
                    } else {
                        "remainder"
                    };
                    return Err(Problem::new(
                        "division-by-zero",
                        span,
                        format!("{what} by zero in a condition"),
                    ));
                }
                return Ok(arithmetic(0));
            }
            let bits = match (unsigned, op) {
                (true, Op::Div) => left.bits / right.bits,
                (true, _) => left.bits % right.bits,
                (false, Op::Div) => (left.bits as i64).wrapping_div(right.bits as i64) as u64,
                (false, _) => (left.bits as i64).wrapping_rem(right.bits as i64) as u64,
            };
            arithmetic(bits)
        }
        Op::Add => arithmetic(left.bits.wrapping_add(right.bits)),
        Op::Sub => arithmetic(left.bits.wrapping_sub(right.bits)),
        Op::Shl | Op::Shr => shift(op == Op::Shl, left, right),
        Op::Lt => Value::truth(less(left, right)),
        Op::Gt => Value::truth(less(right, left)),
        Op::Le => Value::truth(!less(right, left)),
        Op::Ge => Value::truth(!less(left, right)),
        Op::Eq => Value::truth(left.bits == right.bits),
        Op::Ne => Value::truth(left.bits != right.bits),
        Op::BitAnd => arithmetic(left.bits & right.bits),
        Op::BitXor => arithmetic(left.bits ^ right.bits),
        Op::BitOr => arithmetic(left.bits | right.bits),
        Op::And => Value::truth(left.is_true() && right.is_true()),
        Op::Or => Value::truth(left.is_true() || right.is_true()),
        Op::Not | Op::Complement => left,
    })
}

/// A shift keeps the left operand's type. A negative count shifts the
/// other way and a count of 64 or more shifts everything out, as in GCC.
fn shift(left_shift: bool, value: Value, count: Value) -> Value {
    let negative = !count.unsigned && (count.bits as i64) < 0;
    let amount = if negative {
        (count.bits as i64).unsigned_abs()
    } else {
        count.bits
    };
    let bits = if left_shift != negative {
        if amount >= 64 {
            0
        } else {
            value.bits << amount
        }
    } else if value.unsigned {
        if amount >= 64 {
            0
        } else {
            value.bits >> amount
        }
    } else {
        (value.bits as i64 >> amount.min(63)) as u64
    };
    Value { bits, ..value }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_literals() {
        assert_eq!(parse_integer("42"), Ok(Value::signed(42)));
        assert_eq!(parse_integer("0x1F"), Ok(Value::signed(31)));
        assert_eq!(parse_integer("017"), Ok(Value::signed(15)));
        assert_eq!(parse_integer("0"), Ok(Value::signed(0)));
        assert_eq!(
            parse_integer("0u").map(|v| (v.bits, v.unsigned)),
            Ok((0, true))
        );
        assert_eq!(
            parse_integer("10UL").map(|v| (v.bits, v.unsigned)),
            Ok((10, true))
        );
        assert_eq!(parse_integer("0b101"), Ok(Value::signed(5)));
        assert!(parse_integer("1.5").is_err());
        assert!(parse_integer("1e3").is_err());
        assert!(parse_integer("08").is_err());
        assert!(parse_integer("12abc").is_err());
        assert!(parse_integer("99999999999999999999").is_err());
        assert_eq!(
            parse_integer("18446744073709551615").map(|v| v.unsigned),
            Ok(true)
        );
    }

    #[test]
    fn character_literals() {
        assert_eq!(parse_character("'a'"), Ok(Value::signed(97)));
        assert_eq!(parse_character("'\\n'"), Ok(Value::signed(10)));
        assert_eq!(parse_character("'\\0'"), Ok(Value::signed(0)));
        assert_eq!(parse_character("'\\101'"), Ok(Value::signed(65)));
        assert!(parse_character("''").is_err());
        assert!(parse_character("'a").is_err());
    }

    #[test]
    fn shifts() {
        assert_eq!(
            shift(true, Value::signed(1), Value::signed(4)),
            Value::signed(16)
        );
        assert_eq!(
            shift(false, Value::signed(-16), Value::signed(2)),
            Value::signed(-4)
        );
        assert_eq!(
            shift(true, Value::signed(1), Value::signed(99)),
            Value::signed(0)
        );
        assert_eq!(
            shift(true, Value::signed(16), Value::signed(-2)),
            Value::signed(4)
        );
        assert_eq!(
            shift(false, Value::signed(-1), Value::signed(200)),
            Value::signed(-1)
        );
    }
}
