//! Go to definition, find references and highlight: all from the scene's
//! index of names.

use raykit_analysis::Analysis;
use raykit_scene::names::NameAt;
use raykit_scene::DefinitionId;
use raykit_span::{FileId, Span};

fn definition_at(analysis: &Analysis, file: FileId, offset: u32) -> Option<DefinitionId> {
    match analysis.scene.names.at(file, offset)? {
        NameAt::Definition(id, _) => Some(id),
        NameAt::Reference(reference) => reference.definition,
    }
}

/// Where the name under the cursor is defined: a surface, object or
/// variable's definition, a macro's `#define`, or the file an `#include`
/// names (its start).
pub fn definition(analysis: &Analysis, file: FileId, offset: u32) -> Option<Span> {
    if let Some(id) = definition_at(analysis, file, offset) {
        return Some(analysis.scene.names.definition(id).span);
    }
    let pre = &analysis.preprocessed;
    if let Some(include) = pre
        .includes
        .iter()
        .find(|include| include.path_span.file == file && include.path_span.contains(offset))
    {
        return include.resolved.map(|target| Span::new(target, 0, 0));
    }
    macro_definition(analysis, file, offset)
}

/// The `#define` in force for the macro use under the cursor.
fn macro_definition(analysis: &Analysis, file: FileId, offset: u32) -> Option<Span> {
    let text = &analysis.db.get(file).text;
    let word = raykit_lexer::tokenize(text).into_iter().find(|t| {
        t.kind == raykit_lexer::TokenKind::Name && t.start <= offset && offset < t.end()
    })?;
    let name = &text[word.range()];
    let before = |span: Span| span.file != file || span.start < word.start;
    analysis
        .preprocessed
        .macros
        .iter()
        .rfind(|m| m.name == name && before(m.name_span))
        .map(|m| m.name_span)
}

/// Every use of the name under the cursor, its definition first when
/// `include_definition`.
pub fn references(
    analysis: &Analysis,
    file: FileId,
    offset: u32,
    include_definition: bool,
) -> Vec<Span> {
    let Some(id) = definition_at(analysis, file, offset) else {
        return Vec::new();
    };
    let names = &analysis.scene.names;
    let definition = include_definition.then(|| names.definition(id).span);
    definition
        .into_iter()
        .chain(names.references_to(id).map(|r| r.span))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn macros_and_includes_lead_to_their_definitions() {
        let text = "#define R 2\n#define R 3\nsphere R 0 0 0\n";
        let analysis = analyse(text);
        let at = text.find("R 0").unwrap() as u32;
        let target = definition(&analysis, analysis.root, at).unwrap();
        assert_eq!(
            target.start as usize,
            text.find("R 3").unwrap(),
            "the definition in force"
        );
    }

    #[test]
    fn definitions_and_references_of_a_surface() {
        let text = "surface red diffuse 1 0 0\nsphere red 1 0 0 0\nsphere red 2 0 0 0\n";
        let analysis = analyse(text);
        let use_at = text.find("red 1").unwrap() as u32 + 1;
        let target = definition(&analysis, analysis.root, use_at).unwrap();
        assert_eq!(&text[target.range()], "red");
        assert_eq!(target.start as usize, text.find("red").unwrap());
        let uses = references(&analysis, analysis.root, use_at, true);
        assert_eq!(uses.len(), 3);
        assert_eq!(references(&analysis, analysis.root, use_at, false).len(), 2);
        assert!(
            definition(&analysis, analysis.root, 0).is_none(),
            "on a keyword"
        );
    }
}
