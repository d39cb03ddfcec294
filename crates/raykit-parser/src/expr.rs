//! Expressions inside parentheses (GRAMMAR.md "Expressions"): names,
//! functions and operators with rayshade's precedence (`^` right-assoc,
//! then unary signs, then `* / %`, then `+ -`). Bare signed numbers are
//! read by the argument loop in `grammar.rs`.

use chumsky::prelude::*;
use raykit_lexer::TokenKind;

use crate::ast::{BinaryOp, Call, Expr, ExprKind, Name, UnaryOp};
use crate::grammar::{Extra, Tokens};
use crate::TokenContext;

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

        let unary = recursive(move |unary| {
            let power = atom
                .clone()
                .then(just(TokenKind::Caret).ignore_then(unary).or_not())
                .map(|(base, exponent): (Expr, Option<Expr>)| match exponent {
                    Some(exponent) => binary(BinaryOp::Pow, base, exponent),
                    None => base,
                });
            sign(c)
                .repeated()
                .foldr(power, |(op, at), operand: Expr| Expr {
                    span: at.join(operand.span),
                    kind: ExprKind::Unary(op, Box::new(operand)),
                })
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
        product
            .clone()
            .foldl(sum_op.then(product).repeated(), |l, (op, r)| {
                binary(op, l, r)
            })
            .boxed()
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
    paren_delimited(c, inner_expr(c))
}
