//! The item dispatcher: reads the leading keyword and hands over to the
//! parser for that item, so an item costs one table look-up, not a trial of
//! every alternative. Broken items are skipped up to the next keyword that
//! can start one, so one file shows all its errors.

use std::cell::OnceCell;
use std::rc::{Rc, Weak};

use chumsky::prelude::*;
use chumsky::recursive::{Indirect, Recursive};
use raykit_lexer::TokenKind as T;

use crate::ast::*;
use crate::context::TokenContext;
use crate::grammar::{here, Extra, Grammar, Input, Tokens, P};

enum Entry<'s> {
    /// An object keyword; each parser reads from its keyword on.
    Object(P<'s, ObjectKind>),
    /// A setting (camera, image, light, ...): not allowed in aggregates.
    Setting(P<'s, ItemKind>),
    /// A surface or named-object definition: allowed everywhere.
    Definition(P<'s, ItemKind>),
}

struct Table<'s> {
    entries: Vec<Option<Entry<'s>>>,
    transforms: P<'s, Vec<Transform>>,
    textures: P<'s, Vec<Texture>>,
}

impl<'s> Table<'s> {
    fn get(&self, kind: T) -> Option<&Entry<'s>> {
        self.entries.get(kind as usize).and_then(Option::as_ref)
    }

    fn starts_item(&self, kind: T) -> bool {
        self.get(kind).is_some()
    }
}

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
            "expected an object, a surface, a light or a setting, found {}",
            crate::errors::describe_token(c, at)
        ),
    };
    Rich::custom(span, message)
}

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
    if let ObjectKind::Aggregate(Aggregate { end: None, .. }) = object {
        inp.emit(Rich::custom(
            SimpleSpan::from(start..start + 1),
            format!(
                "this `{}` has no `end`",
                c.kind(start).and_then(T::keyword_text).unwrap_or_default()
            ),
        ));
    }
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
    Ok(Instance {
        object: Object {
            kind: object,
            keyword: c.site(start),
            span: c.span(SimpleSpan::from(start..object_end)),
        },
        transforms: transforms.into_boxed_slice(),
        textures: textures.into_boxed_slice(),
    })
}

fn item<'s>(
    c: &'s TokenContext<'s>,
    table: &Table<'s>,
    inp: &mut Input<'s, '_>,
    nested: bool,
) -> Result<Item, Rich<'s, T>> {
    let start = here(inp);
    let kind = match inp.peek().and_then(|kind| table.get(kind)) {
        Some(Entry::Object(_)) => ItemKind::Instance(Box::new(instance(c, table, inp)?)),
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
        None => return Err(not_an_item(c, start, nested)),
    };
    Ok(Item {
        kind,
        keyword: c.site(start),
        span: c.span(SimpleSpan::from(start..here(inp))),
    })
}

/// Skips a broken item: its first token, then everything that cannot start
/// an item (nor, inside an aggregate, close it).
fn skip_broken<'s>(c: &'s TokenContext<'s>, table: Rc<Table<'s>>, nested: bool) -> P<'s, Item> {
    let closes = move |kind: &T| nested && *kind == T::KwEnd;
    any()
        .filter(move |kind: &T| !closes(kind))
        .then(
            any()
                .filter(move |kind: &T| !table.starts_item(*kind) && !closes(kind))
                .repeated(),
        )
        .map_with(move |_, e| {
            let at: SimpleSpan = e.span();
            Item {
                kind: ItemKind::Invalid,
                keyword: c.site(at.start),
                span: c.span(at),
            }
        })
        .boxed()
}

/// The whole file: items until the end of the input.
pub(crate) fn file<'s>(c: &'s TokenContext<'s>) -> P<'s, Vec<Item>> {
    let grammar = Grammar::new(c);
    // Aggregates contain items and `name` contains an instance, so some
    // parsers need the table before it exists; they find it here at parse
    // time.
    let late_table: Rc<OnceCell<Weak<Table<'s>>>> = Rc::default();
    let with_table = move |late: &Rc<OnceCell<Weak<Table<'s>>>>, inp: &mut Input<'s, '_>| {
        // Weak, or the table and the parsers in it would keep each other
        // alive after the parse.
        late.get()
            .and_then(Weak::upgrade)
            .ok_or_else(|| not_an_item(c, here(inp), true))
    };

    let mut nested_item: Recursive<Indirect<'s, 's, Tokens<'s>, Item, Extra<'s>>> =
        Recursive::declare();
    let skip_nested = {
        let late = late_table.clone();
        custom(move |inp: &mut Input<'s, '_>| {
            let table = with_table(&late, inp)?;
            inp.parse(skip_broken(c, table, true))
        })
    };
    let nested_recovering = nested_item
        .clone()
        .recover_with(via_parser(skip_nested))
        .boxed();
    let instance_parser = {
        let late = late_table.clone();
        custom(move |inp: &mut Input<'s, '_>| {
            let table = with_table(&late, inp)?;
            instance(c, &table, inp)
        })
        .boxed()
    };

    let mut entries: Vec<Option<Entry<'s>>> = (0..=T::Error as usize).map(|_| None).collect();
    for (kind, parser) in grammar.objects(nested_recovering) {
        entries[kind as usize] = Some(Entry::Object(parser));
    }
    for (kind, parser) in grammar.settings() {
        entries[kind as usize] = Some(Entry::Setting(parser));
    }
    for (kind, parser) in grammar.definitions(instance_parser) {
        entries[kind as usize] = Some(Entry::Definition(parser));
    }
    let table = Rc::new(Table {
        entries,
        transforms: grammar.transforms(),
        textures: grammar.textures(),
    });
    // Set once, here, before any parsing starts.
    let _ = late_table.set(Rc::downgrade(&table));

    {
        // The table holds this parser (inside every aggregate), so it may
        // hold the table only weakly.
        let late = late_table.clone();
        nested_item.define(custom(move |inp: &mut Input<'s, '_>| {
            let table = with_table(&late, inp)?;
            item(c, &table, inp, true)
        }));
    }
    let top = {
        let table = table.clone();
        custom(move |inp: &mut Input<'s, '_>| item(c, &table, inp, false))
    };
    top.recover_with(via_parser(skip_broken(c, table, false)))
        .repeated()
        .collect::<Vec<_>>()
        .then_ignore(end())
        .boxed()
}
