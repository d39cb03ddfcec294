//! Renaming a surface, named object or variable: every definition and use,
//! in the file and in the files it includes.

use raykit_analysis::Analysis;
use raykit_lexer::TokenKind;
use raykit_scene::names::NameAt;
use raykit_span::{FileId, Span};

use crate::navigation::references;

const BUILTINS: &[&str] = &[
    "pi", "dtor", "rtod", "time", "frame", "sin", "cos", "tan", "asin", "acos", "atan", "sqrt",
    "hypot", "linear",
];

/// The name under the cursor, if it can be renamed.
pub fn prepare_rename(analysis: &Analysis, file: FileId, offset: u32) -> Result<Span, String> {
    match analysis.scene.names.at(file, offset) {
        Some(NameAt::Definition(_, definition)) => Ok(definition.span),
        Some(NameAt::Reference(reference)) if reference.definition.is_some() => Ok(reference.span),
        Some(NameAt::Reference(_)) => {
            Err("this name is not defined, so there is nothing to rename".to_owned())
        }
        None => Err("only surfaces, named objects and variables can be renamed".to_owned()),
    }
}

/// Why `name` cannot be a new name, if it cannot.
pub fn invalid_new_name(name: &str) -> Option<String> {
    let mut lexer = raykit_lexer::lex(name, 0);
    let single_name = matches!((lexer.next(), lexer.next()), (Some(token), None) if token.kind == TokenKind::Name);
    if TokenKind::keyword(name).is_some() {
        Some(format!("`{name}` is a keyword"))
    } else if BUILTINS.contains(&name) {
        Some(format!("`{name}` is a builtin"))
    } else if !single_name {
        Some(format!(
            "`{name}` is not a name: a letter, then letters, digits, `.`, `_` or `-`"
        ))
    } else {
        None
    }
}

/// The spans to replace with the new name.
pub fn rename(analysis: &Analysis, file: FileId, offset: u32) -> Result<Vec<Span>, String> {
    prepare_rename(analysis, file, offset)?;
    Ok(references(analysis, file, offset, true))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn renames_every_use_and_refuses_keywords() {
        let text = "surface red diffuse 1 0 0\nsphere red 1 0 0 0\nobject red thing\n";
        let analysis = analyse(text);
        let at = text.find("red 1").unwrap() as u32;
        let spans = rename(&analysis, analysis.root, at).unwrap();
        assert_eq!(spans.len(), 3);
        assert!(spans.iter().all(|s| &text[s.range()] == "red"));
        assert!(
            prepare_rename(&analysis, analysis.root, 0).is_err(),
            "a keyword"
        );
        assert!(
            prepare_rename(&analysis, analysis.root, text.find("thing").unwrap() as u32).is_err(),
            "undefined"
        );
        assert!(invalid_new_name("wood").is_some());
        assert!(invalid_new_name("pi").is_some());
        assert!(invalid_new_name("two words").is_some());
        assert_eq!(invalid_new_name("copper-2"), None);
    }
}
