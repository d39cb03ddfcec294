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

/// Where the name under the cursor is defined.
pub fn definition(analysis: &Analysis, file: FileId, offset: u32) -> Option<Span> {
    let id = definition_at(analysis, file, offset)?;
    Some(analysis.scene.names.definition(id).span)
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
