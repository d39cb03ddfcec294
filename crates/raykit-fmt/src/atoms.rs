//! Atoms: the significant tokens grouped into the units the layout engine
//! places. A signed number, a parenthesised expression or a macro call
//! (`EXPAND(0.7)`) is one atom, so no line break ever falls inside one and
//! its inner spacing is kept (touching tokens stay touching).

use raykit_lexer::TokenKind;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum AtomKind {
    Keyword(TokenKind),
    /// Certainly a value: a number, a signed number, a `( ... )`.
    Value,
    /// A name directly followed by `( ... )`: a function-like macro use.
    Call,
    /// A bare name: a surface or object name, or an object-like macro.
    Name,
    /// A path such as `../maps/planet.map`.
    Filename,
    /// A stray character or a `(` never closed: the item holding it is left
    /// as written.
    Broken,
    /// Punctuation outside parentheses.
    Other,
}

/// Significant tokens `first..end` forming one unit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Atom {
    pub first: u32,
    pub end: u32,
    pub kind: AtomKind,
}

/// Groups significant tokens (`kinds`) into atoms. `joined[i]` says token
/// `i` touches token `i - 1` in the source, with no trivia between.
pub(crate) fn atoms(kinds: &[TokenKind], joined: &[bool]) -> Vec<Atom> {
    let mut atoms = Vec::with_capacity(kinds.len());
    let mut i = 0;
    while i < kinds.len() {
        let (end, kind) = atom_at(kinds, joined, i);
        atoms.push(Atom {
            first: i as u32,
            end: end as u32,
            kind,
        });
        i = end;
    }
    atoms
}

fn atom_at(kinds: &[TokenKind], joined: &[bool], i: usize) -> (usize, AtomKind) {
    match kinds[i] {
        TokenKind::Number => (i + 1, AtomKind::Value),
        TokenKind::LParen => parenthesised(kinds, i),
        TokenKind::Name => name_or_call(kinds, joined, i),
        TokenKind::Filename => (i + 1, AtomKind::Filename),
        TokenKind::Error => (i + 1, AtomKind::Broken),
        TokenKind::Plus | TokenKind::Minus => match kinds.get(i + 1) {
            Some(TokenKind::Number) => (i + 2, AtomKind::Value),
            Some(TokenKind::LParen) => parenthesised(kinds, i + 1),
            // `-r` where `r` is a macro for a number.
            Some(TokenKind::Name) => name_or_call(kinds, joined, i + 1),
            _ => (i + 1, AtomKind::Other),
        },
        kind if kind.is_keyword() => (i + 1, AtomKind::Keyword(kind)),
        _ => (i + 1, AtomKind::Other),
    }
}

fn name_or_call(kinds: &[TokenKind], joined: &[bool], i: usize) -> (usize, AtomKind) {
    // Only a `(` touching the name is read as a macro's arguments:
    // `sphere r (x) 0 0 0` is a surface name and a radius.
    if kinds.get(i + 1) == Some(&TokenKind::LParen) && joined[i + 1] {
        match parenthesised(kinds, i + 1) {
            (end, AtomKind::Value) => (end, AtomKind::Call),
            broken => broken,
        }
    } else {
        (i + 1, AtomKind::Name)
    }
}

/// The `( ... )` opening at `open`. An expression never holds a keyword,
/// so one met before the closing `)` ends the atom as broken.
fn parenthesised(kinds: &[TokenKind], open: usize) -> (usize, AtomKind) {
    let mut depth = 0usize;
    let mut stray_character = false;
    for (at, kind) in kinds.iter().enumerate().skip(open) {
        match kind {
            TokenKind::LParen => depth += 1,
            TokenKind::RParen => {
                depth -= 1;
                if depth == 0 {
                    let kind = if stray_character {
                        AtomKind::Broken
                    } else {
                        AtomKind::Value
                    };
                    return (at + 1, kind);
                }
            }
            TokenKind::Error => stray_character = true,
            kind if kind.is_keyword() => return (at, AtomKind::Broken),
            _ => {}
        }
    }
    (kinds.len(), AtomKind::Broken)
}
