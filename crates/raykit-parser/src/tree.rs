//! The syntax tree, put together from the parser's pieces.

use crate::ast::{Aggregate, File, Instance, Item, ItemKind, NameDef, Object, ObjectKind};
use crate::pieces::{Opening, Piece};

/// Aggregates nested deeper than this keep no items. The scene model
/// leaves out (and reports) objects nested [`MAX_PARSED_NESTING`] - 1 deep
/// at the latest, so nothing it would keep is lost, and readers of the
/// tree may recurse once per level.
pub const MAX_PARSED_NESTING: usize = 10_001;

/// Builds the tree from pieces handed over in file order.
#[derive(Default)]
pub struct TreeBuilder {
    items: Vec<Item>,
    /// The aggregates not yet closed, innermost last, with their items.
    open: Vec<(Opening, Vec<Item>)>,
}

impl TreeBuilder {
    pub fn push(&mut self, piece: Piece) {
        match piece {
            Piece::Item(item) => self.add(item),
            Piece::Instance {
                instance,
                keyword,
                span,
            } => self.add(Item {
                kind: ItemKind::Instance(Box::new(instance)),
                keyword,
                span,
            }),
            Piece::Open(opening) => self.open.push((opening, Vec::new())),
            Piece::Close(closing) => {
                // The parser closes only what it opened.
                let Some((opening, items)) = self.open.pop() else {
                    return;
                };
                let instance = Instance {
                    object: Object {
                        kind: ObjectKind::Aggregate(Aggregate {
                            kind: opening.kind,
                            items,
                            end: closing.end,
                        }),
                        keyword: opening.keyword,
                        span: closing.object,
                    },
                    transforms: closing.transforms,
                    textures: closing.textures,
                };
                let kind = match opening.naming {
                    Some(name) => ItemKind::NameDef(Box::new(NameDef {
                        name: *name,
                        instance,
                    })),
                    None => ItemKind::Instance(Box::new(instance)),
                };
                self.add(Item {
                    kind,
                    keyword: opening.start,
                    span: closing.item,
                });
            }
        }
    }

    fn add(&mut self, item: Item) {
        let depth = self.open.len();
        match self.open.last_mut() {
            None => self.items.push(item),
            Some((_, items)) if depth <= MAX_PARSED_NESTING => items.push(item),
            // Taken apart without recursion, as an aggregate is.
            Some(_) => drop(Aggregate {
                kind: crate::ast::AggregateKind::List,
                items: vec![item],
                end: None,
            }),
        }
    }

    pub fn finish(self) -> File {
        File { items: self.items }
    }
}
