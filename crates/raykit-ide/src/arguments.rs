//! Which keyword each number of the written file belongs to, and which of
//! its parameters: the ground for inlay hints, signature help and hovers on
//! numbers. It reads the written tokens, so it works on files that do not
//! parse and around macro uses.

use raykit_lexer::{tokenize, Token, TokenKind};

use crate::keywords::{keyword_doc, KeywordDoc, Param, Role};

/// One argument: a signed number or a parenthesised expression.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Slot {
    pub start: u32,
    pub end: u32,
    pub keyword: &'static KeywordDoc,
    /// Where the keyword is written.
    pub keyword_start: u32,
    /// Which number of the keyword's this is, from 0.
    pub index: usize,
    pub param: &'static Param,
    /// The number's place inside its parameter (0 for the first).
    pub within: usize,
}

#[derive(Clone, Copy)]
struct Owner {
    doc: &'static KeywordDoc,
    start: u32,
    taken: usize,
}

impl Owner {
    fn new(doc: &'static KeywordDoc, start: u32) -> Self {
        Owner {
            doc,
            start,
            taken: 0,
        }
    }
}

/// The argument slots of `text`, in order.
pub fn slots(text: &str) -> Vec<Slot> {
    let tokens: Vec<Token> = tokenize(text)
        .into_iter()
        .filter(|t| !t.kind.is_trivia())
        .collect();
    let mut slots = Vec::new();
    let mut owner: Option<Owner> = None;
    // A primitive or light waiting while an inline surface component reads
    // its own numbers.
    let mut waiting: Option<Owner> = None;
    let mut i = 0;
    while i < tokens.len() {
        let token = tokens[i];
        let word = &text[token.range()];
        match token.kind {
            kind if kind.is_keyword() => {
                let doc = keyword_doc(word);
                let after_light = owner.is_some_and(|o| o.doc.keyword == "light");
                match doc {
                    Some(doc) if doc.role == Role::SurfaceComponent && !after_light => {
                        if let Some(current) =
                            owner.filter(|o| o.doc.role != Role::SurfaceComponent)
                        {
                            waiting = Some(current);
                        }
                        owner = Some(Owner::new(doc, token.start));
                    }
                    Some(doc) if after_light && word == "ambient" => {
                        // `light I ambient` takes no numbers of its own.
                        owner = Some(Owner {
                            taken: usize::MAX,
                            ..Owner::new(doc, token.start)
                        });
                        waiting = None;
                    }
                    Some(doc) => {
                        owner = Some(Owner::new(doc, token.start));
                        waiting = None;
                    }
                    None => {
                        owner = None;
                        waiting = None;
                    }
                }
                i += 1;
            }
            TokenKind::Number | TokenKind::Minus | TokenKind::Plus | TokenKind::LParen => {
                let end = argument_end(&tokens, i);
                let Some(end) = end else {
                    i += 1;
                    continue;
                };
                let (start, stop) = (token.start, tokens[end].end());
                let placed = place(&mut owner, &mut waiting);
                if let Some((current, (param, within))) = placed {
                    slots.push(Slot {
                        start,
                        end: stop,
                        keyword: current.doc,
                        keyword_start: current.start,
                        index: current.taken - 1,
                        param,
                        within,
                    });
                }
                i = end + 1;
            }
            TokenKind::Name
                if tokens
                    .get(i + 1)
                    .is_some_and(|t| t.kind == TokenKind::LParen) =>
            {
                // A macro use with arguments: its parentheses are not ours.
                i = matching_paren(&tokens, i + 1).map_or(tokens.len(), |close| close + 1);
            }
            _ => i += 1,
        }
    }
    slots
}

/// Takes the next number for the current owner, handing back to a waiting
/// primitive once an inline surface component has all of its numbers.
fn place(
    owner: &mut Option<Owner>,
    waiting: &mut Option<Owner>,
) -> Option<(Owner, (&'static Param, usize))> {
    loop {
        let current = owner.as_mut()?;
        if let Some(found) = current.doc.param_of_number(current.taken) {
            current.taken += 1;
            return Some((*current, found));
        }
        *owner = waiting.take();
    }
}

/// The last token of the argument starting at `i`, if one starts there.
fn argument_end(tokens: &[Token], i: usize) -> Option<usize> {
    match tokens[i].kind {
        TokenKind::Number => Some(i),
        TokenKind::Minus | TokenKind::Plus => {
            (tokens.get(i + 1)?.kind == TokenKind::Number).then_some(i + 1)
        }
        TokenKind::LParen => matching_paren(tokens, i),
        _ => None,
    }
}

fn matching_paren(tokens: &[Token], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (j, token) in tokens.iter().enumerate().skip(open) {
        match token.kind {
            TokenKind::LParen => depth += 1,
            TokenKind::RParen => {
                depth -= 1;
                if depth == 0 {
                    return Some(j);
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn described(text: &str) -> Vec<(String, &'static str, &'static str, usize)> {
        slots(text)
            .into_iter()
            .map(|s| {
                (
                    text[s.start as usize..s.end as usize].to_owned(),
                    s.keyword.keyword,
                    s.param.name,
                    s.within,
                )
            })
            .collect()
    }

    #[test]
    fn numbers_belong_to_their_keyword_and_parameter() {
        let found = described("sphere red 1.5 - 2 (x*2) 0 translate 1 2 3");
        assert_eq!(
            found,
            vec![
                ("1.5".to_owned(), "sphere", "radius", 0),
                ("- 2".to_owned(), "sphere", "centre", 0),
                ("(x*2)".to_owned(), "sphere", "centre", 1),
                ("0".to_owned(), "sphere", "centre", 2),
                ("1".to_owned(), "translate", "offset", 0),
                ("2".to_owned(), "translate", "offset", 1),
                ("3".to_owned(), "translate", "offset", 2),
            ]
        );
    }

    #[test]
    fn inline_surfaces_hand_back_to_the_primitive() {
        let found = described("sphere ambient .1 .2 .3 specpow 5 1 0 0 0");
        let owners: Vec<_> = found.iter().map(|f| (f.1, f.2)).collect();
        assert_eq!(
            owners[..4],
            [
                ("ambient", "colour"),
                ("ambient", "colour"),
                ("ambient", "colour"),
                ("specpow", "exponent")
            ]
        );
        assert_eq!(owners[4], ("sphere", "radius"));
        assert_eq!(owners[5], ("sphere", "centre"));
    }

    #[test]
    fn lights_and_macros() {
        let found = described("light 1 point 0 0 5\nlight .2 ambient\nEXPAND(0.7) sphere 1 0 0 0");
        let owners: Vec<_> = found.iter().map(|f| (f.1, f.2)).collect();
        assert_eq!(
            owners,
            vec![
                ("light", "intensity"),
                ("point", "position"),
                ("point", "position"),
                ("point", "position"),
                ("light", "intensity"),
                ("sphere", "radius"),
                ("sphere", "centre"),
                ("sphere", "centre"),
                ("sphere", "centre"),
            ]
        );
    }
}
