//! The outline of a file: camera, lights, surfaces, named objects and
//! aggregates, nested as written.

use raykit_analysis::Analysis;
use raykit_parser::ast::{Item, ItemKind, ObjectKind};
use raykit_span::Span;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SymbolKind {
    Camera,
    Light,
    Surface,
    Object,
    Aggregate,
    Variable,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Symbol {
    pub name: String,
    pub detail: Option<String>,
    pub kind: SymbolKind,
    /// The whole item.
    pub span: Span,
    /// The part to select: the name, or the keyword.
    pub selection: Span,
    pub children: Vec<Symbol>,
}

/// The symbols of the root file, in order.
pub fn document_symbols(analysis: &Analysis) -> Vec<Symbol> {
    let text = |span: Span| analysis.db.text(span).to_owned();
    symbols_of(&analysis.parse.file.items, &|span| text(span))
        .into_iter()
        .filter(|symbol| symbol.span.file == analysis.root)
        .collect()
}

fn symbols_of(items: &[Item], text: &dyn Fn(Span) -> String) -> Vec<Symbol> {
    items.iter().filter_map(|item| symbol(item, text)).collect()
}

fn symbol(item: &Item, text: &dyn Fn(Span) -> String) -> Option<Symbol> {
    let leaf = |name: String, kind: SymbolKind, selection: Span| Symbol {
        name,
        detail: None,
        kind,
        span: item.span,
        selection,
        children: Vec::new(),
    };
    Some(match &item.kind {
        kind if kind.is_camera() => leaf(text(item.keyword), SymbolKind::Camera, item.keyword),
        ItemKind::Light(light) => Symbol {
            detail: Some(text(light.kind_span)),
            ..leaf("light".to_owned(), SymbolKind::Light, item.keyword)
        },
        ItemKind::SurfaceDef(definition) => leaf(
            definition.name.text.to_string(),
            SymbolKind::Surface,
            definition.name.span,
        ),
        ItemKind::Define { name, .. } => {
            leaf(name.text.to_string(), SymbolKind::Variable, name.span)
        }
        ItemKind::NameDef(definition) => Symbol {
            detail: Some(text(definition.instance.object.keyword)),
            children: children(&definition.instance.object.kind, text),
            ..leaf(
                definition.name.text.to_string(),
                SymbolKind::Object,
                definition.name.span,
            )
        },
        ItemKind::Instance(instance) => match &instance.object.kind {
            ObjectKind::Aggregate(_) => Symbol {
                children: children(&instance.object.kind, text),
                ..leaf(text(item.keyword), SymbolKind::Aggregate, item.keyword)
            },
            _ => return None,
        },
        _ => return None,
    })
}

fn children(object: &ObjectKind, text: &dyn Fn(Span) -> String) -> Vec<Symbol> {
    match object {
        ObjectKind::Aggregate(aggregate) => symbols_of(&aggregate.items, text),
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn outline_nests_aggregates_and_names() {
        let analysis = analyse(
            "eyep 0 -8 0\nlight 1 point 0 0 5\nsurface red diffuse 1 0 0\ndefine r 2\n\
             name pair list sphere 1 0 0 0 union sphere 1 0 0 0 box 0 0 0 1 1 1 end end\nsphere 1 0 0 0\n",
        );
        let symbols = document_symbols(&analysis);
        let names: Vec<_> = symbols.iter().map(|s| (s.name.as_str(), s.kind)).collect();
        assert_eq!(
            names,
            vec![
                ("eyep", SymbolKind::Camera),
                ("light", SymbolKind::Light),
                ("red", SymbolKind::Surface),
                ("r", SymbolKind::Variable),
                ("pair", SymbolKind::Object),
            ]
        );
        assert_eq!(symbols[1].detail.as_deref(), Some("point"));
        let pair = &symbols[4];
        assert_eq!(pair.detail.as_deref(), Some("list"));
        assert_eq!(pair.children.len(), 1, "the union inside the list");
        assert_eq!(pair.children[0].kind, SymbolKind::Aggregate);
    }
}
