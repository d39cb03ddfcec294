//! What the parser hands over, in file order: items, and aggregates as a
//! head, their items and an `end`. [`crate::TreeBuilder`] puts the pieces
//! together into the syntax tree; a reader that needs no tree (a one-shot
//! check of a large scene) takes them one by one instead.

use raykit_span::Span;

use crate::ast::{AggregateKind, Instance, Item, Name, Texture, Transform};

#[derive(Clone, PartialEq, Debug)]
pub enum Piece {
    /// A whole item; never an aggregate, nor an object that is not named.
    Item(Item),
    /// An object that is neither an aggregate nor named, with what is
    /// written after it: an item whose kind would be
    /// [`ItemKind::Instance`](crate::ast::ItemKind::Instance). Most of a
    /// large scene's pieces are these, so they are handed over out of the
    /// box that kind puts them in.
    Instance {
        instance: Instance,
        /// Where the item starts: the object's keyword.
        keyword: Span,
        span: Span,
    },
    /// The head of an aggregate: the pieces up to the matching
    /// [`Piece::Close`] are its items.
    Open(Opening),
    /// The end of the innermost open aggregate.
    Close(Closing),
}

#[derive(Clone, PartialEq, Debug)]
pub struct Opening {
    pub kind: AggregateKind,
    /// The aggregate's keyword (`list`, `grid`, ...).
    pub keyword: Span,
    /// `name NAME` written before it.
    pub naming: Option<Box<Name>>,
    /// The item's first keyword: `name` if it is named, else `keyword`.
    pub start: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Closing {
    /// The `end` keyword; `None` when the file ended first.
    pub end: Option<Span>,
    pub transforms: Box<[Transform]>,
    pub textures: Box<[Texture]>,
    /// The object, from its keyword to its `end` (to the last token of the
    /// file without one).
    pub object: Span,
    /// The whole item, from its first keyword to its last texture.
    pub item: Span,
}
