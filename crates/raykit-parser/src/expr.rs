//! Expressions inside parentheses (GRAMMAR.md "Expressions"): names,
//! functions and operators with rayshade's precedence (`^` right-assoc,
//! then unary signs, then `* / %`, then `+ -`). Bare signed numbers are
//! read by the argument loop in `grammar.rs`.

use chumsky::prelude::*;
use raykit_lexer::TokenKind;

use crate::ast::{BinaryOp, Call, Expr, ExprKind, Name, UnaryOp};
use crate::grammar::{here, Extra, Input, Tokens};
use crate::TokenContext;

/// How deep an expression may nest: parentheses, calls, `^` and signs,
/// and operator chains (`1+1+...` is as deep as it is long). The parser
/// recurses once per level and every later stage walks the tree, so a
/// deeper one is an error instead of a stack overflow or gigabytes of
/// parser state.
pub const MAX_EXPRESSION_DEPTH: u32 = 256;

fn too_deep(at: usize) -> Rich<'static, TokenKind> {
    Rich::custom(
        SimpleSpan::from(at..at + 1),
        format!(
            "this expression nests more than {MAX_EXPRESSION_DEPTH} deep, the most raykit reads"
        ),
    )
}

/// `inner`, refused once expressions are open [`MAX_EXPRESSION_DEPTH`]
/// deep.
fn depth_limited<'s, O: 's>(
    c: &'s TokenContext<'s>,
    inner: impl Parser<'s, Tokens<'s>, O, Extra<'s>> + Clone + 's,
) -> impl Parser<'s, Tokens<'s>, O, Extra<'s>> + Clone {
    custom(move |inp: &mut Input<'s, '_>| {
        let depth = c.expression_depth.get();
        if depth >= MAX_EXPRESSION_DEPTH {
            return Err(too_deep(here(inp)));
        }
        c.expression_depth.set(depth + 1);
        let result = inp.parse(&inner);
        c.expression_depth.set(depth);
        result
    })
}

/// The depth of `expr`'s tree in operators and calls, counted without
/// recursion. Parentheses do not count: the parser's own limit has
/// already bounded them, and counting them twice would report one
/// problem twice.
fn depth(expr: &Expr) -> u32 {
    let mut deepest = 0;
    let mut pending = vec![(expr, 1)];
    while let Some((expr, level)) = pending.pop() {
        deepest = deepest.max(level);
        match &expr.kind {
            ExprKind::Paren(inner) => pending.push((inner, level)),
            ExprKind::Unary(_, inner) => pending.push((inner, level + 1)),
            ExprKind::Binary(_, operands) => {
                pending.extend(operands.iter().map(|operand| (operand, level + 1)))
            }
            ExprKind::Call(call) => pending.extend(call.args.iter().map(|arg| (arg, level + 1))),
            ExprKind::Number(_) | ExprKind::Var(_) | ExprKind::Invalid => {}
        }
    }
    deepest
}

/// Takes `expr` apart node by node: dropping a deep tree as a whole
/// recurses once per level.
fn dismantle(expr: Expr) {
    let mut pending = vec![expr];
    while let Some(expr) = pending.pop() {
        match expr.kind {
            ExprKind::Unary(_, inner) | ExprKind::Paren(inner) => pending.push(*inner),
            ExprKind::Binary(_, operands) => pending.extend(*operands),
            ExprKind::Call(call) => pending.extend(call.args),
            ExprKind::Number(_) | ExprKind::Var(_) | ExprKind::Invalid => {}
        }
    }
}

fn number<'s>(c: &'s TokenContext<'s>) -> impl Parser<'s, Tokens<'s>, Expr, Extra<'s>> + Clone {
    just(TokenKind::Number).map_with(move |_, e| {
        let at: SimpleSpan = e.span();
        Expr {
            kind: ExprKind::Number(c.number(at.start)),
            span: c.span(at),
        }
    })
}

fn sign<'s>(
    c: &'s TokenContext<'s>,
) -> impl Parser<'s, Tokens<'s>, (UnaryOp, raykit_span::Span), Extra<'s>> + Clone {
    select! {
        TokenKind::Minus => UnaryOp::Neg,
        TokenKind::Plus => UnaryOp::Plus,
    }
    .map_with(move |op, e| (op, c.span(e.span())))
}

/// A name inside parentheses.
fn variable<'s>(c: &'s TokenContext<'s>) -> impl Parser<'s, Tokens<'s>, Name, Extra<'s>> + Clone {
    just(TokenKind::Name).map_with(move |_, e| {
        let at: SimpleSpan = e.span();
        Name {
            text: c.text(at.start).into(),
            span: c.span(at),
        }
    })
}

fn paren_delimited<'s, P>(
    c: &'s TokenContext<'s>,
    inner: P,
) -> impl Parser<'s, Tokens<'s>, Expr, Extra<'s>> + Clone
where
    P: Parser<'s, Tokens<'s>, Expr, Extra<'s>> + Clone + 's,
{
    inner
        .delimited_by(just(TokenKind::LParen), just(TokenKind::RParen))
        .map_with(move |inner, e| Expr {
            kind: ExprKind::Paren(Box::new(inner)),
            span: c.span(e.span()),
        })
        .recover_with(via_parser(nested_delimiters(
            TokenKind::LParen,
            TokenKind::RParen,
            [],
            move |at| Expr {
                kind: ExprKind::Invalid,
                span: c.span(at),
            },
        )))
}

/// The expression language inside one pair of parentheses.
fn inner_expr<'s>(c: &'s TokenContext<'s>) -> impl Parser<'s, Tokens<'s>, Expr, Extra<'s>> + Clone {
    recursive(move |expr| {
        let call = variable(c)
            .then(
                expr.clone()
                    .separated_by(just(TokenKind::Comma))
                    .at_least(1)
                    .collect::<Vec<_>>()
                    .delimited_by(just(TokenKind::LParen), just(TokenKind::RParen)),
            )
            .map_with(move |(function, args), e| Expr {
                kind: ExprKind::Call(Box::new(Call { function, args })),
                span: c.span(e.span()),
            });
        let misread_path = just(TokenKind::Filename).validate(move |_, e, emitter| {
            let at: SimpleSpan = e.span();
            emitter.emit(Rich::custom(
                at,
                format!(
                    "`{}` reads as a file name, not a division: write spaces around `/`",
                    c.text(at.start)
                ),
            ));
            Expr {
                kind: ExprKind::Invalid,
                span: c.span(at),
            }
        });
        let atom = choice((
            number(c),
            call,
            variable(c).map(|name| Expr {
                span: name.span,
                kind: ExprKind::Var(Box::new(name)),
            }),
            paren_delimited(c, expr.clone()),
            misread_path,
        ))
        .labelled("a number, a name or `(`")
        .boxed();

        // `-a ^ -b ^ c` is -(a ^ (-(b ^ c))): signs bind looser than `^`,
        // which is right-associative. Read as a flat run of signed atoms
        // and folded from the right, so a long run does not nest the parser.
        let signed_atom = sign(c).repeated().collect::<Vec<_>>().then(atom);
        let unary = signed_atom
            .clone()
            .then(
                just(TokenKind::Caret)
                    .ignore_then(signed_atom)
                    .repeated()
                    .collect::<Vec<_>>(),
            )
            .map(|(first, rest)| {
                let mut run = std::iter::once(first).chain(rest).rev();
                let (signs, last) = run.next().expect("a run has its first atom");
                let mut value = with_signs(signs, last);
                for (signs, base) in run {
                    value = with_signs(signs, binary(BinaryOp::Pow, base, value));
                }
                value
            })
            .boxed();

        let product_op = select! {
            TokenKind::Star => BinaryOp::Mul,
            TokenKind::Slash => BinaryOp::Div,
            TokenKind::Percent => BinaryOp::Mod,
        };
        // `a /b` lexes as the name `a` and the file name `/b`.
        let misread_division = misread_path.map(|path| (BinaryOp::Div, path));
        let product = unary
            .clone()
            .foldl(
                choice((product_op.then(unary), misread_division)).repeated(),
                |l, (op, r)| binary(op, l, r),
            )
            .boxed();
        let sum_op = select! {
            TokenKind::Plus => BinaryOp::Add,
            TokenKind::Minus => BinaryOp::Sub,
        };
        let sum = product
            .clone()
            .foldl(sum_op.then(product).repeated(), |l, (op, r)| {
                binary(op, l, r)
            });
        depth_limited(c, sum).boxed()
    })
}

/// `operand` under its signs, the first written outermost.
fn with_signs(signs: Vec<(UnaryOp, raykit_span::Span)>, operand: Expr) -> Expr {
    signs
        .into_iter()
        .rev()
        .fold(operand, |operand, (op, at)| Expr {
            span: at.join(operand.span),
            kind: ExprKind::Unary(op, Box::new(operand)),
        })
}

fn binary(op: BinaryOp, left: Expr, right: Expr) -> Expr {
    Expr {
        span: left.span.join(right.span),
        kind: ExprKind::Binary(op, Box::new([left, right])),
    }
}

/// A parenthesised argument: `( ... )` with the whole expression language.
pub(crate) fn paren_argument<'s>(
    c: &'s TokenContext<'s>,
) -> impl Parser<'s, Tokens<'s>, Expr, Extra<'s>> + Clone {
    // Operator chains grow the tree without nesting the parser.
    paren_delimited(c, inner_expr(c)).validate(move |expr, e, emitter| {
        if depth(&expr) <= MAX_EXPRESSION_DEPTH {
            return expr;
        }
        let at: SimpleSpan = e.span();
        emitter.emit(too_deep(at.start));
        dismantle(expr);
        Expr {
            kind: ExprKind::Invalid,
            span: c.span(at),
        }
    })
}
