//! The item dispatcher: reads the leading keyword and hands over to the
//! parser for that item, so an item costs one table look-up, not a trial of
//! every alternative. Broken items are skipped up to the next keyword that
//! can start one, so one file shows all its errors.
//!
//! An aggregate is not read as one item: its head (`grid 4 4 4`), each
//! item inside it and its `end` are [`Piece`]s of their own, handed over
//! in file order. The parser never recurses into aggregates, and a reader
//! may build the scene from the pieces without holding the tree.

use std::rc::Rc;

use chumsky::prelude::*;
use raykit_lexer::TokenKind as T;

use crate::ast::*;
use crate::context::{OpenAggregate, TokenContext};
use crate::grammar::{here, Extra, Grammar, Input, Tokens, P};
use crate::pieces::{Closing, Opening, Piece};

enum Entry<'s> {
    /// An object keyword; each parser reads from its keyword on.
    Object(P<'s, ObjectKind>),
    /// A setting (camera, image, light, ...): not allowed in aggregates.
    Setting(P<'s, ItemKind>),
    /// A surface definition or `applysurf`: allowed everywhere.
    Definition(P<'s, ItemKind>),
    /// The head of an aggregate.
    Opener(P<'s, AggregateKind>),
    /// `name NAME`, before the object it names: allowed everywhere.
    Naming(P<'s, Name>),
}

pub(crate) struct Table<'s> {
    entries: Vec<Option<Entry<'s>>>,
    transforms: P<'s, Vec<Transform>>,
    textures: P<'s, Vec<Texture>>,
}

impl<'s> Table<'s> {
    fn get(&self, kind: T) -> Option<&Entry<'s>> {
        self.entries.get(kind as usize).and_then(Option::as_ref)
    }

    pub(crate) fn starts_item(&self, kind: T) -> bool {
        self.get(kind).is_some()
    }

    /// The keyword that starts an item nearest to a misspelt `word`.
    pub(crate) fn nearest_item_keyword(&self, word: &str) -> Option<&'static str> {
        let keywords = raykit_lexer::KEYWORDS
            .iter()
            .filter(|kind| self.starts_item(**kind))
            .filter_map(|kind| kind.keyword_text());
        raykit_diagnostics::closest_match(word, keywords)
    }
}

/// How the error at a token that cannot start an item begins.
pub(crate) const NOT_AN_ITEM: &str = "expected an object, a surface, a light or a setting";

fn not_an_item<'s>(c: &TokenContext<'s>, at: usize, nested: bool) -> Rich<'s, T> {
    let span = SimpleSpan::from(at..at + 1);
    let message = match c.kind(at) {
        None => "expected an item, found the end of the file".to_owned(),
        Some(T::KwEnd) if !nested => {
            "`end` has no `list`, `grid`, `union`, `intersect` or `difference` to close".to_owned()
        }
        Some(
            kind @ (T::KwTranslate | T::KwScale | T::KwRotate | T::KwTransform | T::KwTexture),
        ) => format!(
            "`{}` must follow an object (transforms first, then textures)",
            kind.keyword_text().unwrap_or_default()
        ),
        Some(_) => format!(
            "{NOT_AN_ITEM}, found {}",
            crate::errors::describe_token(c, at)
        ),
    };
    Rich::custom(span, message)
}

/// The transforms and the textures written after an object or an `end`.
type Decorations = (Box<[Transform]>, Box<[Texture]>);

fn decorations<'s>(table: &Table<'s>, inp: &mut Input<'s, '_>) -> Result<Decorations, Rich<'s, T>> {
    // Most objects have neither: a peek is cheaper than the parsers' calls.
    let transforms = match inp.peek() {
        Some(T::KwTranslate | T::KwScale | T::KwRotate | T::KwTransform) => {
            inp.parse(&table.transforms)?
        }
        _ => Vec::new(),
    };
    let textures = match inp.peek() {
        Some(T::KwTexture) => inp.parse(&table.textures)?,
        _ => Vec::new(),
    };
    Ok((transforms.into_boxed_slice(), textures.into_boxed_slice()))
}

/// An object that is not an aggregate, and what is written after it.
fn instance<'s>(
    c: &'s TokenContext<'s>,
    table: &Table<'s>,
    inp: &mut Input<'s, '_>,
) -> Result<Instance, Rich<'s, T>> {
    let start = here(inp);
    let object = match inp.peek().and_then(|kind| table.get(kind)) {
        Some(Entry::Object(parser)) => inp.parse(parser)?,
        _ => return Err(not_an_item(c, start, true)),
    };
    let object_end = here(inp);
    let (transforms, textures) = decorations(table, inp)?;
    Ok(Instance {
        object: Object {
            kind: object,
            keyword: c.site(start),
            span: c.span(SimpleSpan::from(start..object_end)),
        },
        transforms,
        textures,
    })
}

/// An item that is not an object: a definition or a setting.
fn item<'s>(
    c: &'s TokenContext<'s>,
    table: &Table<'s>,
    inp: &mut Input<'s, '_>,
    nested: bool,
) -> Result<Item, Rich<'s, T>> {
    let start = here(inp);
    let kind = match inp.peek().and_then(|kind| table.get(kind)) {
        Some(Entry::Definition(parser)) => inp.parse(parser)?,
        Some(Entry::Setting(parser)) => {
            let kind = inp.parse(parser)?;
            if nested {
                inp.emit(Rich::custom(
                    SimpleSpan::from(start..start + 1),
                    format!(
                        "`{}` cannot appear inside an aggregate: only objects, surfaces, `applysurf` and `name` can",
                        c.text(start)
                    ),
                ));
            }
            kind
        }
        Some(Entry::Object(_) | Entry::Opener(_) | Entry::Naming(_)) | None => {
            return Err(not_an_item(c, start, nested))
        }
    };
    Ok(Item {
        kind,
        keyword: c.site(start),
        span: c.span(SimpleSpan::from(start..here(inp))),
    })
}

/// The head of an aggregate at the next token, `naming` it if given; the
/// aggregate is open from here on.
fn open<'s>(
    c: &'s TokenContext<'s>,
    parser: &P<'s, AggregateKind>,
    inp: &mut Input<'s, '_>,
    start: usize,
    naming: Option<Name>,
) -> Result<Piece, Rich<'s, T>> {
    let at = here(inp);
    let kind = inp.parse(parser)?;
    let token = &c.tokens[at];
    c.open.borrow_mut().push(OpenAggregate {
        keyword: token.kind.keyword_text().unwrap_or_default(),
        site: c.site(at),
        start: c.site(start),
        expansion: token.expansion,
    });
    Ok(Piece::Open(Opening {
        kind,
        keyword: c.site(at),
        naming: naming.map(Box::new),
        start: c.site(start),
    }))
}

/// `end` and what is written after it: the innermost open aggregate is
/// complete.
fn close<'s>(
    c: &'s TokenContext<'s>,
    table: &Table<'s>,
    inp: &mut Input<'s, '_>,
) -> Result<Piece, Rich<'s, T>> {
    let at = here(inp);
    inp.skip();
    let (transforms, textures) = decorations(table, inp)?;
    let opened = c.open.borrow_mut().pop();
    let opened = opened.expect("`end` is read as a closing only inside an aggregate");
    let end = c.site(at);
    let last = c.site(here(inp) - 1);
    Ok(Piece::Close(Closing {
        end: Some(end),
        transforms,
        textures,
        object: opened.site.join(end),
        item: opened.start.join(last),
    }))
}

/// The next piece: an item, the head of an aggregate, or an `end`.
fn piece<'s>(
    c: &'s TokenContext<'s>,
    table: &Table<'s>,
    inp: &mut Input<'s, '_>,
) -> Result<Piece, Rich<'s, T>> {
    let nested = !c.open.borrow().is_empty();
    let start = here(inp);
    match inp.peek().and_then(|kind| table.get(kind)) {
        Some(Entry::Opener(parser)) => open(c, parser, inp, start, None),
        Some(Entry::Naming(parser)) => {
            let name = inp.parse(parser)?;
            if let Some(Entry::Opener(parser)) = inp.peek().and_then(|kind| table.get(kind)) {
                return open(c, parser, inp, start, Some(name));
            }
            let instance = instance(c, table, inp)?;
            Ok(Piece::Item(Item {
                kind: ItemKind::NameDef(Box::new(NameDef { name, instance })),
                keyword: c.site(start),
                span: c.span(SimpleSpan::from(start..here(inp))),
            }))
        }
        Some(Entry::Object(_)) => {
            let instance = instance(c, table, inp)?;
            Ok(Piece::Instance {
                instance,
                keyword: c.site(start),
                span: c.span(SimpleSpan::from(start..here(inp))),
            })
        }
        None if nested && inp.peek() == Some(T::KwEnd) => close(c, table, inp),
        _ => item(c, table, inp, nested).map(Piece::Item),
    }
}

/// Skips a broken item: its first token, then everything that cannot start
/// an item (nor, inside an aggregate, close it).
fn skip_broken<'s>(
    c: &'s TokenContext<'s>,
    table: &Table<'s>,
    inp: &mut Input<'s, '_>,
) -> Result<Piece, Rich<'s, T>> {
    let nested = !c.open.borrow().is_empty();
    let closes = |kind: T| nested && kind == T::KwEnd;
    let start = here(inp);
    match inp.peek() {
        Some(kind) if !closes(kind) => inp.skip(),
        _ => return Err(not_an_item(c, start, nested)),
    }
    while let Some(kind) = inp.peek() {
        if table.starts_item(kind) || closes(kind) {
            break;
        }
        inp.skip();
    }
    let at = SimpleSpan::from(start..here(inp));
    Ok(Piece::Item(Item {
        kind: ItemKind::Invalid,
        keyword: c.site(start),
        span: c.span(at),
    }))
}

/// The dispatch table of every item's parser.
pub(crate) fn table<'s>(c: &'s TokenContext<'s>) -> Table<'s> {
    let grammar = Grammar::new(c);
    let mut entries: Vec<Option<Entry<'s>>> = (0..=T::Error as usize).map(|_| None).collect();
    for (kind, parser) in grammar.objects() {
        entries[kind as usize] = Some(Entry::Object(parser));
    }
    for (kind, parser) in grammar.settings() {
        entries[kind as usize] = Some(Entry::Setting(parser));
    }
    for (kind, parser) in grammar.definitions() {
        entries[kind as usize] = Some(Entry::Definition(parser));
    }
    for (kind, parser) in grammar.openers() {
        entries[kind as usize] = Some(Entry::Opener(parser));
    }
    entries[T::KwName as usize] = Some(Entry::Naming(grammar.naming()));
    Table {
        entries,
        transforms: grammar.transforms(),
        textures: grammar.textures(),
    }
}

/// Reads pieces from the start of the tokens, handing each over, until the
/// next piece would start at or after `c.stop` (or the tokens end); gives
/// the index of the first token not read.
pub(crate) fn pieces<'s>(
    c: &'s TokenContext<'s>,
    table: Rc<Table<'s>>,
) -> impl Parser<'s, Tokens<'s>, usize, Extra<'s>> {
    let skipping = table.clone();
    let recovering =
        custom(move |inp: &mut Input<'s, '_>| piece(c, &table, inp)).recover_with(via_parser(
            custom(move |inp: &mut Input<'s, '_>| skip_broken(c, &skipping, inp)),
        ));
    custom(move |inp: &mut Input<'s, '_>| {
        while here(inp) < c.stop.get() && inp.peek().is_some() {
            let before = here(inp);
            match inp.parse(&recovering) {
                Ok(piece) => (c.hand_over.borrow_mut())(piece),
                // Only a broken `end` fails both the piece and the skip;
                // it is dropped so that reading goes on.
                Err(error) => {
                    inp.emit(error);
                    if here(inp) == before {
                        inp.skip();
                    }
                }
            }
        }
        Ok(here(inp))
    })
    .lazy()
}
