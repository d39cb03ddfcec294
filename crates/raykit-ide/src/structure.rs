//! Folding ranges, selection ranges and document links: the shape of the
//! written file.

use std::path::PathBuf;

use raykit_analysis::Analysis;
use raykit_lexer::{tokenize, TokenKind};
use raykit_parser::ast::{Item, ItemKind, ObjectKind, TextureKind};
use raykit_span::{FileId, Span};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum FoldKind {
    Region,
    Comment,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Fold {
    pub span: Span,
    pub kind: FoldKind,
}

fn multiline(analysis: &Analysis, span: Span) -> bool {
    analysis.db.text(span).contains('\n')
}

/// Aggregates, multi-line items (a surface with its components, an object
/// with its transforms) and multi-line comments of the root file.
pub fn folding_ranges(analysis: &Analysis) -> Vec<Fold> {
    let root = analysis.root;
    let mut folds = Vec::new();
    let mut stack: Vec<&Item> = analysis.parse.file.items.iter().rev().collect();
    while let Some(item) = stack.pop() {
        if item.span.file == root && multiline(analysis, item.span) {
            folds.push(Fold {
                span: item.span,
                kind: FoldKind::Region,
            });
        }
        let object = match &item.kind {
            ItemKind::Instance(instance) => Some(&instance.object.kind),
            ItemKind::NameDef(definition) => Some(&definition.instance.object.kind),
            _ => None,
        };
        if let Some(ObjectKind::Aggregate(aggregate)) = object {
            stack.extend(aggregate.items.iter().rev());
        }
    }
    let text = &analysis.db.get(root).text;
    folds.extend(
        tokenize(text)
            .into_iter()
            .filter(|t| matches!(t.kind, TokenKind::Comment | TokenKind::UnterminatedComment))
            .map(|t| Span::new(root, t.start, t.end()))
            .filter(|span| multiline(analysis, *span))
            .map(|span| Fold {
                span,
                kind: FoldKind::Comment,
            }),
    );
    folds.sort_by_key(|f| f.span.start);
    folds
}

/// The spans around `offset`, innermost first: the token, then each item
/// that contains it.
pub fn selection_ranges(analysis: &Analysis, file: FileId, offset: u32) -> Vec<Span> {
    let text = &analysis.db.get(file).text;
    let mut spans: Vec<Span> = tokenize(text)
        .into_iter()
        .find(|t| t.start <= offset && offset < t.end() && !t.kind.is_trivia())
        .map(|t| Span::new(file, t.start, t.end()))
        .into_iter()
        .collect();
    let mut items = &analysis.parse.file.items[..];
    let mut enclosing = Vec::new();
    while let Some(item) = items
        .iter()
        .find(|item| item.span.file == file && item.span.start <= offset && offset <= item.span.end)
    {
        enclosing.push(item.span);
        items = match &item.kind {
            ItemKind::Instance(instance) => match &instance.object.kind {
                ObjectKind::Aggregate(aggregate) => &aggregate.items,
                _ => &[],
            },
            ItemKind::NameDef(definition) => match &definition.instance.object.kind {
                ObjectKind::Aggregate(aggregate) => &aggregate.items,
                _ => &[],
            },
            _ => &[],
        };
    }
    spans.extend(enclosing.into_iter().rev());
    spans.push(Span::new(file, 0, text.len() as u32));
    spans.dedup();
    spans
}

/// A file name in the scene and the file it names.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Link {
    pub span: Span,
    pub target: PathBuf,
}

/// `#include` lines and the heightfield, image and colormap files named in
/// the root file, where the files exist. Data files are looked for
/// beside the scene, as `raykit render` does.
pub fn document_links(analysis: &Analysis) -> Vec<Link> {
    let root = analysis.root;
    let mut links: Vec<Link> = analysis
        .preprocessed
        .includes
        .iter()
        .filter(|include| include.path_span.file == root)
        .filter_map(|include| {
            let file = analysis.db.get(include.resolved?);
            Some(Link {
                span: include.path_span,
                target: file.path.clone()?,
            })
        })
        .collect();
    let folder = analysis
        .db
        .get(root)
        .path
        .as_ref()
        .and_then(|p| p.parent().map(PathBuf::from));
    let Some(folder) = folder else {
        return links;
    };
    let mut names = Vec::new();
    let mut stack: Vec<&Item> = analysis.parse.file.items.iter().collect();
    while let Some(item) = stack.pop() {
        let instance = match &item.kind {
            ItemKind::Instance(instance) => &**instance,
            ItemKind::NameDef(definition) => &definition.instance,
            _ => continue,
        };
        match &instance.object.kind {
            ObjectKind::Primitive {
                primitive: raykit_parser::ast::Primitive::Heightfield { file },
                ..
            } => names.push(&**file),
            ObjectKind::Aggregate(aggregate) => stack.extend(&aggregate.items),
            _ => {}
        }
        for texture in &instance.textures {
            match &texture.kind {
                TextureKind::Image { file, .. } | TextureKind::Mount { colormap: file, .. } => {
                    names.push(file)
                }
                TextureKind::Marble {
                    colormap: Some(file),
                }
                | TextureKind::Fbm {
                    colormap: Some(file),
                    ..
                } => names.push(file),
                _ => {}
            }
        }
    }
    links.extend(
        names
            .into_iter()
            .filter(|name| name.span.file == root)
            .filter_map(|name| {
                let target = folder.join(&*name.text);
                target.is_file().then_some(Link {
                    span: name.span,
                    target,
                })
            }),
    );
    links.sort_by_key(|link| link.span.start);
    links
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn folds_aggregates_multiline_items_and_comments() {
        let text = "/* a\n long comment */\nsurface red\n\tdiffuse 1 0 0\nlist\n\tsphere 1 0 0 0\n\tlist\n\t\tsphere 1 0 0 0\n\tend\nend\nsphere 1 0 0 0\n";
        let analysis = analyse(text);
        let folds = folding_ranges(&analysis);
        let texts: Vec<(&str, FoldKind)> = folds
            .iter()
            .map(|f| (&text[f.span.range()], f.kind))
            .collect();
        assert_eq!(texts.len(), 4, "{texts:?}");
        assert_eq!(texts[0].1, FoldKind::Comment);
        assert!(texts[1].0.starts_with("surface red"));
        assert!(texts[2].0.starts_with("list") && texts[2].0.ends_with("end"));
        assert!(texts[3].0.starts_with("list\n\t\tsphere"));
    }

    #[test]
    fn selections_grow_from_the_token_outward() {
        let text = "list\n\tsphere 1 0 0 0\nend\n";
        let analysis = analyse(text);
        let at = text.find("1 0").unwrap() as u32;
        let spans: Vec<&str> = selection_ranges(&analysis, analysis.root, at)
            .into_iter()
            .map(|s| &text[s.range()])
            .collect();
        assert_eq!(
            spans,
            vec!["1", "sphere 1 0 0 0", "list\n\tsphere 1 0 0 0\nend", text]
        );
    }
}
