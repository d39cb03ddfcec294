//! Semantic tokens: the written file's tokens, told apart by what they
//! are, names by what they name.

use std::collections::HashMap;

use raykit_analysis::Analysis;
use raykit_lexer::{tokenize, TokenKind};
use raykit_scene::names::NameKind;
use raykit_span::Span;

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum SemanticKind {
    Keyword,
    Number,
    Comment,
    /// A preprocessor line or a macro use.
    Macro,
    Surface,
    Object,
    Variable,
    /// `pi`, `sin`, `linear`, ...
    Builtin,
    FileName,
}

impl SemanticKind {
    pub const ALL: [SemanticKind; 9] = [
        SemanticKind::Keyword,
        SemanticKind::Number,
        SemanticKind::Comment,
        SemanticKind::Macro,
        SemanticKind::Surface,
        SemanticKind::Object,
        SemanticKind::Variable,
        SemanticKind::Builtin,
        SemanticKind::FileName,
    ];
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct SemanticToken {
    pub span: Span,
    pub kind: SemanticKind,
}

const BUILTINS: &[&str] = &[
    "pi", "dtor", "rtod", "time", "frame", "sin", "cos", "tan", "asin", "acos", "atan", "sqrt",
    "hypot", "linear",
];

/// The tokens of the root file worth colouring, in order.
pub fn semantic_tokens(analysis: &Analysis) -> Vec<SemanticToken> {
    let root = analysis.root;
    let names = &analysis.scene.names;
    let mut named: HashMap<u32, NameKind> = HashMap::new();
    for definition in &names.definitions {
        if definition.span.file == root {
            named.insert(definition.span.start, definition.target.kind());
        }
    }
    for reference in &names.references {
        if reference.span.file == root {
            named.insert(reference.span.start, reference.kind);
        }
    }
    let macros: std::collections::HashSet<&str> = analysis
        .preprocessed
        .macros
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    let text = &analysis.db.get(root).text;
    tokenize(text)
        .into_iter()
        .filter_map(|token| {
            let word = &text[token.range()];
            let kind = match token.kind {
                kind if kind.is_keyword() => SemanticKind::Keyword,
                TokenKind::Number => SemanticKind::Number,
                TokenKind::Comment | TokenKind::UnterminatedComment => SemanticKind::Comment,
                TokenKind::Directive => SemanticKind::Macro,
                TokenKind::Filename => SemanticKind::FileName,
                TokenKind::Name => match named.get(&token.start) {
                    Some(NameKind::Surface) => SemanticKind::Surface,
                    Some(NameKind::Object) => SemanticKind::Object,
                    Some(NameKind::Variable) => SemanticKind::Variable,
                    None if macros.contains(word) => SemanticKind::Macro,
                    None if BUILTINS.contains(&word) => SemanticKind::Builtin,
                    None => return None,
                },
                _ => return None,
            };
            Some(SemanticToken {
                span: Span::new(root, token.start, token.end()),
                kind,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn names_are_told_apart() {
        let text = "#define R 2\n/* c */ surface red diffuse 1 0 0\ndefine k 3\nname o sphere red R 0 0 0\nobject o translate (k*pi) 0 0\n";
        let analysis = analyse(text);
        let tokens = semantic_tokens(&analysis);
        let kind_of = |word: &str, nth: usize| {
            let start = text.match_indices(word).nth(nth).unwrap().0 as u32;
            tokens
                .iter()
                .find(|t| t.span.start == start)
                .map(|t| t.kind)
        };
        assert_eq!(kind_of("#define", 0), Some(SemanticKind::Macro));
        assert_eq!(kind_of("/* c */", 0), Some(SemanticKind::Comment));
        assert_eq!(kind_of("surface", 0), Some(SemanticKind::Keyword));
        assert_eq!(kind_of("red", 0), Some(SemanticKind::Surface));
        assert_eq!(kind_of("red", 1), Some(SemanticKind::Surface));
        assert_eq!(
            kind_of("R ", 1),
            Some(SemanticKind::Macro),
            "the use, not the #define line"
        );
        assert_eq!(kind_of("k", 0), Some(SemanticKind::Variable));
        assert_eq!(kind_of("k*", 0), Some(SemanticKind::Variable));
        assert_eq!(kind_of("o ", 0), Some(SemanticKind::Object));
        assert_eq!(kind_of("pi", 0), Some(SemanticKind::Builtin));
        assert_eq!(kind_of("1 0 0", 0), Some(SemanticKind::Number));
    }
}
