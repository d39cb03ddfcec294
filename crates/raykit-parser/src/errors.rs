//! chumsky's errors, turned into diagnostics in the user's words.

use chumsky::error::{Rich, RichPattern, RichReason};
use raykit_diagnostics::Diagnostic;
use raykit_lexer::TokenKind;
use raykit_preprocessor::{ExpansionId, Preprocessed};

use crate::context::{OpenAggregate, TokenContext};
use crate::items::{Table, NOT_AN_ITEM};

/// "the name `foo`", "`sphere`", "the end of the file".
pub(crate) fn describe_token(c: &TokenContext<'_>, index: usize) -> String {
    match c.kind(index) {
        None => "the end of the file".to_owned(),
        Some(kind) if kind.is_keyword() => format!("`{}`", c.text(index)),
        Some(TokenKind::Number) => format!("the number `{}`", c.text(index)),
        Some(TokenKind::Name) => format!("the name `{}`", c.text(index)),
        Some(TokenKind::Filename) => format!("the file name `{}`", c.text(index)),
        Some(kind) => kind.describe().to_owned(),
    }
}

fn describe_pattern(pattern: &RichPattern<'_, TokenKind>) -> Option<String> {
    Some(match pattern {
        RichPattern::Token(kind) => match kind.keyword_text() {
            Some(text) => format!("`{text}`"),
            None => kind.describe().to_owned(),
        },
        RichPattern::Label(label) => label.to_string(),
        RichPattern::Identifier(text) => format!("`{text}`"),
        RichPattern::EndOfInput => "the end of the file".to_owned(),
        _ => return None,
    })
}

fn list_alternatives(mut items: Vec<String>) -> String {
    items.dedup();
    match items.len() {
        0 => "something else".to_owned(),
        1 => items.remove(0),
        n => format!("{} or {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

/// The diagnostic of a parse error; a name where an item must start gets
/// the nearest item keyword offered (`spere`: did you mean `sphere`?).
pub(crate) fn to_diagnostic(
    c: &TokenContext<'_>,
    table: &Table<'_>,
    error: &Rich<'_, TokenKind>,
) -> Diagnostic {
    let at = *error.span();
    let message = match error.reason() {
        RichReason::Custom(message) => message.clone(),
        RichReason::ExpectedFound { expected, .. } => {
            let mut wanted: Vec<String> = expected.iter().filter_map(describe_pattern).collect();
            wanted.sort();
            format!(
                "expected {}, found {}",
                list_alternatives(wanted),
                describe_token(c, at.start)
            )
        }
    };
    let misspelt = (message.starts_with(NOT_AN_ITEM) && c.kind(at.start) == Some(TokenKind::Name))
        .then(|| c.text(at.start))
        .and_then(|word| Some((word, table.nearest_item_keyword(word)?)));
    let mut diagnostic = Diagnostic::error("syntax", c.span(at), message);
    if let Some((word, keyword)) = misspelt {
        diagnostic = diagnostic.with_suggestion(c.span(at), word, keyword);
    }
    if let Some(token) = c.tokens.get(at.start) {
        diagnostic = with_macro_notes(c.pre, diagnostic, token.expansion);
    }
    diagnostic
}

/// An aggregate the file ended inside of.
pub(crate) fn no_end(pre: &Preprocessed, opened: &OpenAggregate) -> Diagnostic {
    let message = format!("this `{}` has no `end`", opened.keyword);
    with_macro_notes(
        pre,
        Diagnostic::error("syntax", opened.site, message),
        opened.expansion,
    )
}

/// Says which macro produced the tokens at fault, outermost use last.
fn with_macro_notes(
    pre: &Preprocessed,
    mut diagnostic: Diagnostic,
    expansion: ExpansionId,
) -> Diagnostic {
    for step in pre.expansion_chain(expansion) {
        diagnostic = diagnostic.with_related(
            step.definition,
            format!(
                "in the expansion of macro `{}`, defined here",
                step.macro_name
            ),
        );
    }
    diagnostic
}
