//! The items of a scene file (GRAMMAR.md "File" onwards).
//!
//! Items are keyword-led, so the item parser dispatches on the leading
//! keyword instead of trying some forty alternatives in turn. Every run of
//! numbers is read whole and its length checked against the keyword's
//! [`Signature`], which gives messages in the user's terms.

use std::cell::{Cell, OnceCell};
use std::rc::Rc;

use chumsky::input::{Emitter, InputRef};
use chumsky::prelude::*;
use raykit_lexer::{TokenKind as T, KEYWORDS};
use raykit_span::Span;

use crate::arity::{exactly, Count, Signature};
use crate::ast::*;
use crate::context::TokenContext;
use crate::expr::paren_argument;

pub(crate) type Tokens<'s> = &'s [T];
pub(crate) type Extra<'s> = extra::Err<Rich<'s, T>>;
pub(crate) type P<'s, O> = Boxed<'s, 's, Tokens<'s>, O, Extra<'s>>;

pub(crate) type Input<'s, 'p> = InputRef<'s, 'p, Tokens<'s>, Extra<'s>>;

/// The index of the next token.
pub(crate) fn here(inp: &Input<'_, '_>) -> usize {
    *inp.cursor().inner()
}

/// Parsers chosen by the next token's kind, without trying the others.
pub(crate) struct KeywordTable<'s, O> {
    parsers: Vec<Option<P<'s, O>>>,
}

impl<'s, O> KeywordTable<'s, O> {
    pub fn new(entries: Vec<(T, P<'s, O>)>) -> Self {
        let mut parsers: Vec<Option<P<'s, O>>> = (0..=T::Error as usize).map(|_| None).collect();
        for (kind, parser) in entries {
            parsers[kind as usize] = Some(parser);
        }
        KeywordTable { parsers }
    }

    pub fn get(&self, kind: T) -> Option<&P<'s, O>> {
        self.parsers.get(kind as usize).and_then(Option::as_ref)
    }
}

/// The numbers of a run whose length has been checked, taken in order.
struct Args {
    exprs: Vec<Expr>,
    taken: usize,
}

impl Args {
    fn new(exprs: Vec<Expr>) -> Self {
        Args { exprs, taken: 0 }
    }

    fn expr(&mut self) -> Expr {
        let invalid = Expr {
            kind: ExprKind::Invalid,
            span: Span::default(),
        };
        match self.exprs.get_mut(self.taken) {
            Some(expr) => {
                self.taken += 1;
                std::mem::replace(expr, invalid)
            }
            None => invalid,
        }
    }

    fn vector(&mut self) -> Vector {
        Vector([self.expr(), self.expr(), self.expr()])
    }

    fn remaining(&self) -> usize {
        self.exprs.len() - self.taken
    }

    /// The emptied vector, room for the next run.
    fn into_room(mut self) -> Vec<Expr> {
        self.exprs.clear();
        self.exprs
    }
}

/// Reads a run of arguments into `args`: signed numbers and parenthesised
/// expressions, up to `limit` of them. Most of a scene's bytes are such
/// runs, so this loop peeks instead of trying alternatives, and ends a run
/// without building an error.
fn read_arguments<'s>(
    c: &'s TokenContext<'s>,
    paren: &P<'s, Expr>,
    inp: &mut Input<'s, '_>,
    limit: usize,
    args: &mut Vec<Expr>,
) -> Result<(), Rich<'s, T>> {
    while args.len() < limit {
        let at = here(inp);
        let (value, end) = match inp.peek() {
            Some(T::Number) => (c.number(at), at),
            Some(sign @ (T::Minus | T::Plus)) if c.kind(at + 1) == Some(T::Number) => {
                inp.skip();
                let value = c.number(at + 1);
                (if sign == T::Minus { -value } else { value }, at + 1)
            }
            Some(T::LParen) => {
                args.push(inp.parse(paren)?);
                continue;
            }
            _ => break,
        };
        inp.skip();
        let span = if end == at {
            c.site(at)
        } else {
            c.site(at).join(c.site(end))
        };
        args.push(Expr {
            kind: ExprKind::Number(value),
            span,
        });
    }
    Ok(())
}

/// Checks a run against `signature`, reporting a mismatch at `at`.
fn check(
    signature: Signature,
    args: Vec<Expr>,
    at: SimpleSpan,
    emitter: &mut Emitter<Rich<'_, T>>,
) -> Option<Args> {
    match signature.mismatch(args.len()) {
        Some(message) => {
            emitter.emit(Rich::custom(at, message));
            None
        }
        None => Some(Args::new(args)),
    }
}

fn one(kw: &'static str, meaning: &'static str) -> Signature {
    exactly(kw, meaning, 1)
}

fn one_of_counts(kw: &'static str, meaning: &'static str, counts: &'static [usize]) -> Signature {
    Signature::new(kw, meaning, Count::OneOf(counts))
}

/// The keyword spelled `text`, or any of its synonyms.
fn keyword<'s>(text: &'static str) -> impl Parser<'s, Tokens<'s>, T, Extra<'s>> + Clone {
    let spellings: &'static [T] = match text {
        "reflect" => &[T::KwReflect, T::KwReflective],
        "transp" => &[T::KwTransp, T::KwTransparent],
        "translu" => &[T::KwTranslu, T::KwTranslucency],
        "screen" => &[T::KwScreen, T::KwResolution],
        "polygon" => &[T::KwPolygon, T::KwPoly],
        _ => {
            let kind = T::keyword(text).unwrap_or(T::Error);
            std::slice::from_ref(KEYWORDS.iter().find(|&&k| k == kind).unwrap_or(&T::Error))
        }
    };
    one_of(spellings)
}

/// The numbers of a flat triangle; longer runs (Phong triangles, polygons)
/// are rarer.
const TYPICAL_LONGEST_RUN: usize = 9;

const COLOR: &str = "a colour: r g b";
const INTENSITY: &str = "a grey level or an r g b colour";

pub(crate) struct Grammar<'s> {
    c: &'s TokenContext<'s>,
    /// A parenthesised expression: built once and shared by every run of
    /// arguments. The expression grammar is the largest part of the item
    /// table, which is built for every batch; one per run made that
    /// 38,000 allocations.
    paren: P<'s, Expr>,
    /// The surface components' parsers: built once and shared by every
    /// object, for the same reason, as they hold runs of arguments.
    components: OnceCell<Rc<Components<'s>>>,
}

type Components<'s> = KeywordTable<'s, Option<SurfaceComponentKind>>;

/// Reads parts led by a keyword of `table` for as long as one comes, each
/// made by `make` from what its parser read, its keyword's site and its
/// span. A part with the wrong count of numbers has been reported and is
/// left out; the reading goes on.
fn read_keyword_led<'s, K, O>(
    c: &'s TokenContext<'s>,
    table: &KeywordTable<'s, Option<K>>,
    inp: &mut Input<'s, '_>,
    make: impl Fn(K, Span, Span) -> O,
) -> Result<Vec<O>, Rich<'s, T>> {
    let mut found = Vec::new();
    while let Some(parser) = inp.peek().and_then(|kind| table.get(kind)) {
        let at = here(inp);
        if let Some(kind) = inp.parse(parser)? {
            found.push(make(
                kind,
                c.site(at),
                c.span(SimpleSpan::from(at..here(inp))),
            ));
        }
    }
    Ok(found)
}

/// A surface if one starts here: a name, `cursurf` or a component.
fn read_optional_surface<'s>(
    c: &'s TokenContext<'s>,
    components: &Components<'s>,
    inp: &mut Input<'s, '_>,
) -> Result<Option<Surface>, Rich<'s, T>> {
    let start = here(inp);
    let base = match inp.peek() {
        Some(T::Name) => {
            inp.skip();
            SurfaceBase::Named(name_at(c, start))
        }
        Some(T::KwCursurf) => {
            inp.skip();
            SurfaceBase::Cursurf(c.site(start))
        }
        Some(kind) if components.get(kind).is_some() => SurfaceBase::Inline,
        _ => return Ok(None),
    };
    let found = read_keyword_led(c, components, inp, |kind, keyword, span| SurfaceComponent {
        kind,
        keyword,
        span,
    })?;
    Ok(Some(Surface {
        base,
        components: found.into_boxed_slice(),
        span: c.span(SimpleSpan::from(start..here(inp))),
    }))
}

/// The name that is token `at`.
fn name_at(c: &TokenContext<'_>, at: usize) -> Name {
    Name {
        text: c.text(at).into(),
        span: c.site(at),
    }
}

impl<'s> Grammar<'s> {
    pub fn new(c: &'s TokenContext<'s>) -> Self {
        Grammar {
            c,
            paren: paren_argument(c).boxed(),
            components: OnceCell::new(),
        }
    }

    /// A run of up to `limit` arguments (see [`read_arguments`]).
    fn arguments(&self, limit: usize) -> P<'s, Vec<Expr>> {
        let c = self.c;
        let paren = self.paren.clone();
        custom(move |inp: &mut Input<'s, '_>| {
            // Room for the longest common run (a triangle's nine numbers)
            // at once, instead of growing through 4, 8 and 16.
            let mut args = Vec::with_capacity(limit.min(TYPICAL_LONGEST_RUN));
            read_arguments(c, &paren, inp, limit, &mut args)?;
            Ok(args)
        })
        .boxed()
    }

    fn args(&self) -> P<'s, Vec<Expr>> {
        self.arguments(usize::MAX)
    }

    /// A keyword (or a synonym) and then a whole run of numbers, checked
    /// against `signature`; a mismatch is reported over both.
    fn run(&self, signature: Signature) -> P<'s, Option<Args>> {
        keyword(signature.keyword)
            .ignore_then(self.args())
            .validate(move |args, e, emitter| check(signature, args, e.span(), emitter))
            .boxed()
    }

    /// A run of numbers after something other than the keyword (a surface,
    /// a file name), checked against `signature`.
    fn run_tail(&self, signature: Signature) -> P<'s, Option<Args>> {
        self.args()
            .validate(move |args, e, emitter| check(signature, args, e.span(), emitter))
            .boxed()
    }

    /// A keyword and at most `n` numbers, so that a surface component
    /// inside a primitive does not eat the primitive's own numbers.
    fn bounded(&self, signature: Signature, n: usize) -> P<'s, Option<Args>> {
        keyword(signature.keyword)
            .ignore_then(self.arguments(n))
            .validate(move |args, e, emitter| check(signature, args, e.span(), emitter))
            .boxed()
    }

    /// A name being defined; a keyword there is reported and read as the name.
    fn new_name(&self, what: &'static str) -> P<'s, Name> {
        let c = self.c;
        any()
            .filter(|k: &T| *k == T::Name || k.is_keyword())
            .validate(move |kind, e, emitter| {
                let at: SimpleSpan = e.span();
                let text = c.text(at.start);
                if kind != T::Name {
                    emitter.emit(Rich::custom(
                        at,
                        format!("`{text}` is a keyword and cannot name {what}"),
                    ));
                }
                Name {
                    text: text.into(),
                    span: c.span(at),
                }
            })
            .labelled("a name")
            .boxed()
    }

    fn name(&self) -> P<'s, Name> {
        self.name_token(&[T::Name], "a name")
    }

    fn filename(&self) -> P<'s, Name> {
        self.name_token(&[T::Name, T::Filename], "a file name")
    }

    /// One token of `kinds`, read as a name.
    fn name_token(&self, kinds: &'static [T], label: &'static str) -> P<'s, Name> {
        let c = self.c;
        one_of(kinds)
            .map_with(move |_, e| {
                let at: SimpleSpan = e.span();
                name_at(c, at.start)
            })
            .labelled(label)
            .boxed()
    }

    fn components(&self) -> Rc<Components<'s>> {
        Rc::clone(
            self.components
                .get_or_init(|| Rc::new(self.surface_components())),
        )
    }

    /// Each surface component's parser, by keyword.
    fn surface_components(&self) -> Components<'s> {
        let color = |kw: &'static str, make: fn(Color) -> SurfaceComponentKind| {
            self.bounded(exactly(kw, COLOR, 3), 3)
                .map(move |args| args.map(|mut a| make(a.vector())))
                .boxed()
        };
        let scalar =
            |kw: &'static str, meaning: &'static str, make: fn(Expr) -> SurfaceComponentKind| {
                self.bounded(one(kw, meaning), 1)
                    .map(move |args| args.map(|mut a| make(a.expr())))
                    .boxed()
            };
        let translu = self
            .bounded(
                exactly("translu", "a strength, a colour and a specular exponent", 5),
                5,
            )
            .map(|args| {
                args.map(|mut a| SurfaceComponentKind::Translu {
                    strength: a.expr(),
                    color: a.vector(),
                    specpow: a.expr(),
                })
            })
            .boxed();
        let reflect = scalar("reflect", "a reflectivity", SurfaceComponentKind::Reflect);
        let transp = scalar("transp", "a transparency", SurfaceComponentKind::Transp);
        KeywordTable::new(vec![
            (
                T::KwAmbient,
                color("ambient", SurfaceComponentKind::Ambient),
            ),
            (
                T::KwDiffuse,
                color("diffuse", SurfaceComponentKind::Diffuse),
            ),
            (
                T::KwSpecular,
                color("specular", SurfaceComponentKind::Specular),
            ),
            (T::KwBody, color("body", SurfaceComponentKind::Body)),
            (
                T::KwSpecpow,
                scalar(
                    "specpow",
                    "a specular exponent",
                    SurfaceComponentKind::Specpow,
                ),
            ),
            (T::KwReflect, reflect.clone()),
            (T::KwReflective, reflect),
            (T::KwTransp, transp.clone()),
            (T::KwTransparent, transp),
            (
                T::KwIndex,
                scalar(
                    "index",
                    "an index of refraction",
                    SurfaceComponentKind::Index,
                ),
            ),
            (
                T::KwExtinct,
                scalar(
                    "extinct",
                    "an extinction coefficient",
                    SurfaceComponentKind::Extinct,
                ),
            ),
            (T::KwTranslu, translu.clone()),
            (T::KwTranslucency, translu),
            (
                T::KwNoshadow,
                just(T::KwNoshadow)
                    .to(Some(SurfaceComponentKind::Noshadow))
                    .boxed(),
            ),
        ])
    }

    /// A surface if one starts here (see [`read_optional_surface`]).
    fn optional_surface(&self) -> P<'s, Option<Surface>> {
        let c = self.c;
        let components = self.components();
        custom(move |inp: &mut Input<'s, '_>| read_optional_surface(c, &components, inp)).boxed()
    }

    fn surface(&self) -> P<'s, Surface> {
        self.optional_surface()
            .try_map(|surface, at| {
                surface.ok_or_else(|| Rich::custom(at, "expected a surface".to_owned()))
            })
            .labelled("a surface")
            .boxed()
    }

    pub(crate) fn transforms(&self) -> P<'s, Vec<Transform>> {
        let c = self.c;
        let vector =
            |kw: &'static str, meaning: &'static str, make: fn(Vector) -> TransformKind| {
                self.run(exactly(kw, meaning, 3))
                    .map(move |a| a.map(|mut a| make(a.vector())))
            };
        let rotate = self
            .run(exactly(
                "rotate",
                "an axis x y z and an angle in degrees",
                4,
            ))
            .map(|a| {
                a.map(|mut a| TransformKind::Rotate {
                    axis: a.vector(),
                    angle: a.expr(),
                })
            });
        let matrix = self
            .run(one_of_counts(
                "transform",
                "a 3x3 matrix row by row and an optional translation",
                &[9, 12],
            ))
            .map(|a| {
                a.map(|mut a| {
                    let rows = Box::new(std::array::from_fn(|_| a.expr()));
                    let translation = (a.remaining() == 3).then(|| Box::new(a.vector()));
                    TransformKind::Matrix { rows, translation }
                })
            });
        let table = KeywordTable::new(vec![
            (
                T::KwTranslate,
                vector("translate", "x y z", TransformKind::Translate).boxed(),
            ),
            (
                T::KwScale,
                vector("scale", "x y z factors", TransformKind::Scale).boxed(),
            ),
            (T::KwRotate, rotate.boxed()),
            (T::KwTransform, matrix.boxed()),
        ]);
        custom(move |inp: &mut Input<'s, '_>| {
            read_keyword_led(c, &table, inp, |kind, keyword, span| Transform {
                kind,
                keyword,
                span,
            })
        })
        .boxed()
    }

    fn mapping(&self) -> P<'s, Option<Mapping>> {
        let c = self.c;
        let projection = select! {
            T::KwSpherical => MappingKind::Spherical,
            T::KwCylindrical => MappingKind::Cylindrical,
            T::KwPlanar => MappingKind::Planar,
        }
        .then(self.run_tail(one_of_counts(
            "map",
            "an optional origin, up axis and u axis: x y z each",
            &[0, 9],
        )))
        .map(|(kind, args)| {
            args.map(|mut a| {
                let axes =
                    (a.remaining() == 9).then(|| Box::new([a.vector(), a.vector(), a.vector()]));
                (kind, axes)
            })
        });
        just(T::KwMap)
            .ignore_then(choice((
                just(T::KwUv).to(Some((MappingKind::Uv, None))),
                projection,
            )))
            .map_with(move |found, e| {
                found.map(|(kind, axes)| Mapping {
                    kind,
                    axes,
                    span: c.span(e.span()),
                })
            })
            .boxed()
    }

    fn image_options(&self) -> P<'s, Vec<ImageOption>> {
        let c = self.c;
        let component = select! {
            T::KwAmbient => Component::Ambient,
            T::KwDiffuse => Component::Diffuse,
            T::KwBody => Component::Body,
            T::KwSpecular => Component::Specular,
            T::KwReflect => Component::Reflect,
            T::KwReflective => Component::Reflect,
            T::KwTransp => Component::Transp,
            T::KwTransparent => Component::Transp,
            T::KwSpecpow => Component::Specpow,
            T::KwBump => Component::Bump,
            T::KwIndex => Component::Index,
        }
        .labelled("a surface component (ambient, diffuse, body, specular, reflect, transp, specpow, bump or index)");
        let pair = |kw: &'static str, meaning: &'static str| self.run(exactly(kw, meaning, 2));
        let option = choice((
            just(T::KwComponent)
                .ignore_then(component)
                .map(|which| Some(ImageOptionKind::Component(which))),
            pair("range", "the high and the low value").map(|a| {
                a.map(|mut a| ImageOptionKind::Range {
                    high: a.expr(),
                    low: a.expr(),
                })
            }),
            just(T::KwSmooth).to(Some(ImageOptionKind::Smooth)),
            just(T::KwTextsurf)
                .ignore_then(self.surface())
                .map(|s| Some(ImageOptionKind::Textsurf(s))),
            pair("tile", "the u and v repetitions").map(|a| {
                a.map(|mut a| ImageOptionKind::Tile {
                    u: a.expr(),
                    v: a.expr(),
                })
            }),
            self.mapping().map(|m| m.map(ImageOptionKind::Map)),
        ));
        option
            .map_with(move |kind, e| {
                let at: SimpleSpan = e.span();
                kind.map(|kind| ImageOption {
                    kind,
                    keyword: c.site(at.start),
                    span: c.span(at),
                })
            })
            .repeated()
            .collect::<Vec<_>>()
            .map(|found| found.into_iter().flatten().collect())
            .boxed()
    }

    fn texture_kind(&self) -> P<'s, TextureKind> {
        let numbers = |kw: &'static str,
                       meaning: &'static str,
                       n: usize,
                       make: fn(&mut Args) -> TextureKind| {
            self.run(exactly(kw, meaning, n))
                .map(move |a| a.map_or(TextureKind::Invalid, |mut a| make(&mut a)))
        };
        let blotch = self
            .run(one("blotch", "a blend factor"))
            .then(self.surface())
            .map(|(a, surface)| match a {
                Some(mut a) => TextureKind::Blotch {
                    blend: a.expr(),
                    surface,
                },
                None => TextureKind::Invalid,
            });
        let fbm = self
            .run(exactly(
                "fbm",
                "an offset, a scale, h, lambda, octaves and a threshold",
                6,
            ))
            .then(self.filename().or_not())
            .map(|(a, colormap)| match a {
                Some(mut a) => TextureKind::Fbm {
                    offset: a.expr(),
                    scale: a.expr(),
                    h: a.expr(),
                    lambda: a.expr(),
                    octaves: a.expr(),
                    threshold: a.expr(),
                    colormap,
                },
                None => TextureKind::Invalid,
            });
        let stripe = self
            .surface()
            .then(self.run_tail(exactly("stripe", "a width and a bump scale", 2)))
            .then(self.mapping().or_not())
            .map(|((surface, a), mapping)| match a {
                Some(mut a) => TextureKind::Stripe {
                    surface,
                    width: a.expr(),
                    bump: a.expr(),
                    mapping: mapping.flatten(),
                },
                None => TextureKind::Invalid,
            });
        let mount = self
            .filename()
            .then(self.run_tail(exactly("mount", "a turbulence and a slope", 2)))
            .map(|(colormap, a)| match a {
                Some(mut a) => TextureKind::Mount {
                    colormap,
                    turbulence: a.expr(),
                    slope: a.expr(),
                },
                None => TextureKind::Invalid,
            });
        choice((
            just(T::KwChecker)
                .ignore_then(self.surface())
                .map(TextureKind::Checker),
            blotch,
            numbers("bump", "a bump scale", 1, |a| TextureKind::Bump {
                scale: a.expr(),
            }),
            just(T::KwMarble)
                .ignore_then(self.filename().or_not())
                .map(|colormap| TextureKind::Marble { colormap }),
            fbm,
            numbers(
                "fbmbump",
                "an offset, a scale, h, lambda and octaves",
                5,
                |a| TextureKind::FbmBump {
                    offset: a.expr(),
                    scale: a.expr(),
                    h: a.expr(),
                    lambda: a.expr(),
                    octaves: a.expr(),
                },
            ),
            just(T::KwWood).to(TextureKind::Wood),
            numbers("gloss", "a glossiness", 1, |a| TextureKind::Gloss {
                glossiness: a.expr(),
            }),
            numbers(
                "cloud",
                "a scale, h, lambda, octaves, cthresh, lthresh and transcale",
                7,
                |a| TextureKind::Cloud {
                    scale: a.expr(),
                    h: a.expr(),
                    lambda: a.expr(),
                    octaves: a.expr(),
                    cthresh: a.expr(),
                    lthresh: a.expr(),
                    transcale: a.expr(),
                },
            ),
            numbers(
                "sky",
                "a scale, h, lambda, octaves, cthresh and lthresh",
                6,
                |a| TextureKind::Sky {
                    scale: a.expr(),
                    h: a.expr(),
                    lambda: a.expr(),
                    octaves: a.expr(),
                    cthresh: a.expr(),
                    lthresh: a.expr(),
                },
            ),
            just(T::KwStripe).ignore_then(stripe),
            numbers(
                "windy",
                "a scale, windscale, chaoscale, bumpscale, octaves, tscale, hscale and offset",
                8,
                |a| TextureKind::Windy {
                    scale: a.expr(),
                    wind_scale: a.expr(),
                    chaos_scale: a.expr(),
                    bump_scale: a.expr(),
                    octaves: a.expr(),
                    tscale: a.expr(),
                    hscale: a.expr(),
                    offset: a.expr(),
                },
            ),
            just(T::KwMount).ignore_then(mount),
            just(T::KwImage)
                .ignore_then(self.filename())
                .then(self.image_options())
                .map(|(file, options)| TextureKind::Image { file, options }),
        ))
        .labelled("a texture type")
        .boxed()
    }

    pub(crate) fn textures(&self) -> P<'s, Vec<Texture>> {
        let c = self.c;
        let texture = just(T::KwTexture)
            .ignore_then(
                self.texture_kind()
                    .map_with(move |kind, e| (kind, c.site(e.span().start))),
            )
            .then(self.transforms())
            .map_with(move |((kind, keyword), transforms), e| Texture {
                kind,
                keyword,
                transforms,
                span: c.span(e.span()),
            })
            .boxed();
        custom(move |inp: &mut Input<'s, '_>| {
            let mut found = Vec::new();
            while inp.peek() == Some(T::KwTexture) {
                found.push(inp.parse(&texture)?);
            }
            Ok(found)
        })
        .boxed()
    }

    fn primitive(
        &self,
        signature: Signature,
        make: fn(&mut Args) -> Primitive,
    ) -> P<'s, ObjectKind> {
        let c = self.c;
        let components = self.components();
        let paren = self.paren.clone();
        // The arguments are read into the same vector object after object,
        // instead of a new one each time.
        let room = Cell::new(Vec::with_capacity(TYPICAL_LONGEST_RUN));
        // One step instead of a chain of combinators: in a scene of many
        // small objects, the chain's own calls cost as much as the reading.
        custom(move |inp: &mut Input<'s, '_>| {
            let start = here(inp);
            // The item table chose this parser by the keyword.
            inp.skip();
            let surface = read_optional_surface(c, &components, inp)?;
            let mut args = room.take();
            read_arguments(c, &paren, inp, usize::MAX, &mut args)?;
            let written = SimpleSpan::from(start..here(inp));
            Ok(match signature.mismatch(args.len()) {
                Some(message) => {
                    inp.emit(Rich::custom(written, message));
                    ObjectKind::Invalid { surface }
                }
                None => {
                    let mut args = Args::new(args);
                    let primitive = make(&mut args);
                    room.set(args.into_room());
                    ObjectKind::Primitive { surface, primitive }
                }
            })
        })
        .boxed()
    }

    /// `[Surface] NAME`: two names are a surface and a name, one is a name.
    fn surface_then<O: 's>(&self, last: P<'s, O>) -> P<'s, (Option<Surface>, O)> {
        choice((
            self.surface().map(Some).then(last.clone()),
            last.map(|found| (None, found)),
        ))
        .boxed()
    }

    pub(crate) fn objects(&self) -> Vec<(T, P<'s, ObjectKind>)> {
        let sphere = self.primitive(exactly("sphere", "a radius and a centre", 4), |a| {
            Primitive::Sphere(Box::new(SphereData {
                radius: a.expr(),
                center: a.vector(),
            }))
        });
        let cube = self.primitive(exactly("box", "two opposite corners", 6), |a| {
            Primitive::Box(Box::new(BoxCorners {
                low: a.vector(),
                high: a.vector(),
            }))
        });
        let plane = self.primitive(exactly("plane", "a point and a normal", 6), |a| {
            Primitive::Plane(Box::new(PlaneData {
                point: a.vector(),
                normal: a.vector(),
            }))
        });
        let disc = self.primitive(exactly("disc", "a radius, a centre and a normal", 7), |a| {
            Primitive::Disc(Box::new(DiscData {
                radius: a.expr(),
                center: a.vector(),
                normal: a.vector(),
            }))
        });
        let cylinder = self.primitive(
            exactly("cylinder", "a radius, a base point and an apex point", 7),
            |a| {
                Primitive::Cylinder(Box::new(CylinderData {
                    radius: a.expr(),
                    base: a.vector(),
                    apex: a.vector(),
                }))
            },
        );
        let cone = self.primitive(
            exactly(
                "cone",
                "a base radius, a base point, an apex radius and an apex point",
                8,
            ),
            |a| {
                Primitive::Cone(Box::new(ConeData {
                    base_radius: a.expr(),
                    base: a.vector(),
                    apex_radius: a.expr(),
                    apex: a.vector(),
                }))
            },
        );
        let torus = self.primitive(
            exactly(
                "torus",
                "a swept radius, a tube radius, a centre and an up direction",
                8,
            ),
            |a| {
                Primitive::Torus(Box::new(TorusData {
                    swept_radius: a.expr(),
                    tube_radius: a.expr(),
                    center: a.vector(),
                    up: a.vector(),
                }))
            },
        );
        let triangle = self.primitive(
            one_of_counts(
                "triangle",
                "three vertices x y z, or three vertices each followed by its normal",
                &[9, 18],
            ),
            |a| {
                if a.remaining() == 9 {
                    Primitive::Triangle {
                        vertices: Box::new([a.vector(), a.vector(), a.vector()]),
                    }
                } else {
                    Primitive::PhongTriangle {
                        vertices: Box::new(std::array::from_fn(|_| (a.vector(), a.vector()))),
                    }
                }
            },
        );
        let triangleuv = self.primitive(
            exactly(
                "triangleuv",
                "three vertices, each with a normal and u v",
                24,
            ),
            |a| Primitive::TriangleUv {
                vertices: Box::new(std::array::from_fn(|_| UvVertex {
                    position: a.vector(),
                    normal: a.vector(),
                    uv: [a.expr(), a.expr()],
                })),
            },
        );
        let polygon = self.primitive(
            Signature::new(
                "polygon",
                "its vertices, x y z each",
                Count::Steps {
                    base: 0,
                    step: 3,
                    min_steps: 1,
                },
            ),
            |a| Primitive::Polygon {
                vertices: (0..a.remaining() / 3).map(|_| a.vector()).collect(),
            },
        );
        let blob = self.primitive(
            Signature::new(
                "blob",
                "a threshold, then a strength, a radius and a centre x y z for each element",
                Count::Steps {
                    base: 1,
                    step: 5,
                    min_steps: 0,
                },
            ),
            |a| {
                Primitive::Blob(Box::new(BlobData {
                    threshold: a.expr(),
                    elements: (0..a.remaining() / 5)
                        .map(|_| BlobElement {
                            strength: a.expr(),
                            radius: a.expr(),
                            center: a.vector(),
                        })
                        .collect(),
                }))
            },
        );
        let heightfield = just(T::KwHeightfield)
            .ignore_then(self.surface_then(self.filename()))
            .map(|(surface, file)| ObjectKind::Primitive {
                surface,
                primitive: Primitive::Heightfield {
                    file: Box::new(file),
                },
            })
            .boxed();
        let reference = just(T::KwObject)
            .ignore_then(self.surface_then(self.name()))
            .map(|(surface, name)| ObjectKind::Reference {
                surface,
                name: Box::new(name),
            })
            .boxed();
        vec![
            (T::KwSphere, sphere),
            (T::KwBox, cube),
            (T::KwPlane, plane),
            (T::KwDisc, disc),
            (T::KwCylinder, cylinder),
            (T::KwCone, cone),
            (T::KwTorus, torus),
            (T::KwTriangle, triangle),
            (T::KwTriangleuv, triangleuv),
            (T::KwPolygon, polygon.clone()),
            (T::KwPoly, polygon),
            (T::KwBlob, blob),
            (T::KwHeightfield, heightfield),
            (T::KwObject, reference),
        ]
    }

    /// The heads of aggregates: their items follow as items of their own,
    /// up to `end`.
    pub(crate) fn openers(&self) -> Vec<(T, P<'s, AggregateKind>)> {
        let plain = |keyword: T, kind: AggregateKind| just(keyword).to(kind).boxed();
        let grid = self
            .run(exactly("grid", "the number of voxels along x, y and z", 3))
            .map(|a| match a {
                Some(mut a) => AggregateKind::Grid(Box::new([a.expr(), a.expr(), a.expr()])),
                None => AggregateKind::List,
            })
            .boxed();
        vec![
            (T::KwList, plain(T::KwList, AggregateKind::List)),
            (T::KwGrid, grid),
            (T::KwUnion, plain(T::KwUnion, AggregateKind::Union)),
            (
                T::KwIntersect,
                plain(T::KwIntersect, AggregateKind::Intersect),
            ),
            (
                T::KwDifference,
                plain(T::KwDifference, AggregateKind::Difference),
            ),
        ]
    }

    /// `name NAME`, before the object it names.
    pub(crate) fn naming(&self) -> P<'s, Name> {
        just(T::KwName)
            .ignore_then(self.new_name("an object"))
            .boxed()
    }

    fn light(&self) -> P<'s, ItemKind> {
        let at_least =
            |kw: &'static str, meaning: &'static str, n: usize| self.run(exactly(kw, meaning, n));
        let kind = choice((
            just(T::KwAmbient).to(Some(LightKind::Ambient)),
            (at_least("point", "a position x y z", 3))
                .map(|a| a.map(|mut a| LightKind::Point { position: a.vector() })),
            (at_least("directional", "a direction x y z", 3))
                .map(|a| a.map(|mut a| LightKind::Directional { direction: a.vector() })),
            (at_least("extended", "a radius and a position", 4))
                .map(|a| {
                    a.map(|mut a| LightKind::Extended {
                        radius: a.expr(),
                        position: a.vector(),
                    })
                }),
            (self.run(one_of_counts(
                    "spot",
                    "a position, a point it aims at, a falloff and optionally the inner and outer angles",
                    &[7, 9],
                )))
                .map(|a| {
                    a.map(|mut a| LightKind::Spot {
                        from: a.vector(),
                        to: a.vector(),
                        falloff: a.expr(),
                        angles: (a.remaining() == 2).then(|| (a.expr(), a.expr())),
                    })
                }),
            (at_least(
                    "area",
                    "a corner, the u corner, u samples, the v corner and v samples",
                    11,
                ))
                .map(|a| {
                    a.map(|mut a| LightKind::Area {
                        corner: a.vector(),
                        u_corner: a.vector(),
                        u_samples: a.expr(),
                        v_corner: a.vector(),
                        v_samples: a.expr(),
                    })
                }),
        ))
        .labelled("a light type (ambient, point, directional, extended, spot or area)")
        .map_with(|kind, e| (kind, e.span()));
        let c = self.c;
        self.run(one_of_counts("light", INTENSITY, &[1, 3]))
            .then(kind)
            .then(just(T::KwNoshadow).or_not())
            .map(move |((intensity, (kind, kind_at)), noshadow)| {
                let (Some(mut intensity), Some(kind)) = (intensity, kind) else {
                    return ItemKind::Invalid;
                };
                let intensity = if intensity.remaining() == 1 {
                    Intensity::Grey(intensity.expr())
                } else {
                    Intensity::Color(intensity.vector())
                };
                ItemKind::Light(Box::new(Light {
                    intensity,
                    kind,
                    kind_span: c.site(kind_at.start),
                    noshadow: noshadow.is_some(),
                }))
            })
            .boxed()
    }

    fn atmosphere(&self) -> P<'s, ItemKind> {
        let c = self.c;
        let effect = choice((
            (self.run(exactly(
                    "mist",
                    "a colour, a thinness colour, a zero height and a scale",
                    8,
                )))
                .map(|a| {
                    a.map(|mut a| EffectKind::Mist {
                        color: a.vector(),
                        thinness: a.vector(),
                        zero: a.expr(),
                        scale: a.expr(),
                    })
                }),
            (self.run(exactly("fog", "a colour and a thinness colour", 6)))
                .map(|a| {
                    a.map(|mut a| EffectKind::Fog {
                        color: a.vector(),
                        thinness: a.vector(),
                    })
                }),
            (self.run(exactly(
                    "fogdeck",
                    "an altitude, an offset, a scale x y z, a chaos scale, octaves, a colour and a thinness colour",
                    13,
                )))
                .map(|a| {
                    a.map(|mut a| EffectKind::Fogdeck {
                        altitude: a.expr(),
                        offset: a.expr(),
                        scale: a.vector(),
                        chaos_scale: a.expr(),
                        octaves: a.expr(),
                        color: a.vector(),
                        thinness: a.vector(),
                    })
                }),
        ))
        .map_with(move |kind, e| {
            let at: SimpleSpan = e.span();
            kind.map(|kind| Effect {
                kind,
                keyword: c.site(at.start),
                span: c.span(at),
            })
        });
        self.run(one_of_counts(
            "atmosphere",
            "an optional index of refraction",
            &[0, 1],
        ))
        .then(effect.repeated().collect::<Vec<_>>())
        .map(|(index, effects)| {
            ItemKind::Atmosphere(Box::new(Atmosphere {
                index: index.and_then(|mut a| (a.remaining() == 1).then(|| a.expr())),
                effects: effects.into_iter().flatten().collect(),
            }))
        })
        .boxed()
    }

    /// The settings: camera, image and animation options, `print`, `define`.
    pub(crate) fn settings(&self) -> Vec<(T, P<'s, ItemKind>)> {
        type Make = fn(&mut Args) -> ItemKind;
        let numbers = |signature: Signature, make: Make| {
            self.run(signature)
                .map(move |a| a.map_or(ItemKind::Invalid, |mut a| make(&mut a)))
                .boxed()
        };
        let vector = |kw: &'static str, meaning: &'static str, make: Make| {
            numbers(exactly(kw, meaning, 3), make)
        };
        let scalar =
            |kw: &'static str, meaning: &'static str, make: Make| numbers(one(kw, meaning), make);
        let eyep = self
            .run(exactly("eyep", "the eye position x y z", 3))
            .then(self.transforms())
            .map(|(a, transforms)| match a {
                Some(mut a) => ItemKind::Eyep(Box::new(Eyep {
                    position: a.vector(),
                    transforms,
                })),
                None => ItemKind::Invalid,
            })
            .boxed();
        let screen = numbers(
            exactly("screen", "the image width and height in pixels", 2),
            |a| ItemKind::Screen {
                x: Box::new(a.expr()),
                y: Box::new(a.expr()),
            },
        );
        let report = just(T::KwReport)
            .ignore_then(just(T::KwVerbose).or_not())
            .then(just(T::KwQuiet).or_not())
            .then(self.run_tail(one_of_counts("report", "an optional line count", &[0, 1])))
            .then(self.filename().or_not())
            .map(|(((verbose, quiet), lines), file)| {
                ItemKind::Report(Box::new(Report {
                    verbose: verbose.is_some(),
                    quiet: quiet.is_some(),
                    lines: lines.and_then(|mut a| (a.remaining() == 1).then(|| a.expr())),
                    file,
                }))
            })
            .boxed();
        let sample = self
            .run(one("sample", "the number of samples per pixel side"))
            .then(select! { T::KwJitter => true, T::KwNojitter => false }.or_not())
            .map(|(a, jitter)| match a {
                Some(mut a) => ItemKind::Sample {
                    samples: Box::new(a.expr()),
                    jitter,
                },
                None => ItemKind::Invalid,
            })
            .boxed();
        let filter = just(T::KwFilter)
            .ignore_then(select! { T::KwBox => FilterKind::Box, T::KwGauss => FilterKind::Gauss })
            .labelled("`box` or `gauss`")
            .then(self.run_tail(one_of_counts("filter", "an optional filter width", &[0, 1])))
            .map(|(kind, width)| ItemKind::Filter {
                kind,
                width: width.and_then(|mut a| (a.remaining() == 1).then(|| Box::new(a.expr()))),
            })
            .boxed();
        let define = just(T::KwDefine)
            .ignore_then(self.new_name("a variable"))
            .then(self.run_tail(one("define", "a value")))
            .map(|(name, a)| match a {
                Some(mut a) => ItemKind::Define {
                    name: Box::new(name),
                    value: Box::new(a.expr()),
                },
                None => ItemKind::Invalid,
            })
            .boxed();
        vec![
            (T::KwEyep, eyep),
            (
                T::KwLookp,
                vector("lookp", "the point looked at, x y z", |a| {
                    ItemKind::Lookp(Box::new(a.vector()))
                }),
            ),
            (
                T::KwUp,
                vector("up", "the up direction x y z", |a| {
                    ItemKind::Up(Box::new(a.vector()))
                }),
            ),
            (
                T::KwFov,
                numbers(
                    one_of_counts(
                        "fov",
                        "the horizontal and optionally the vertical field of view in degrees",
                        &[1, 2],
                    ),
                    |a| ItemKind::Fov {
                        horizontal: Box::new(a.expr()),
                        vertical: (a.remaining() == 1).then(|| Box::new(a.expr())),
                    },
                ),
            ),
            (
                T::KwAperture,
                scalar("aperture", "the aperture radius", |a| {
                    ItemKind::Aperture(Box::new(a.expr()))
                }),
            ),
            (
                T::KwFocaldist,
                scalar("focaldist", "the focal distance", |a| {
                    ItemKind::Focaldist(Box::new(a.expr()))
                }),
            ),
            (
                T::KwEyesep,
                scalar("eyesep", "the eye separation", |a| {
                    ItemKind::Eyesep(Box::new(a.expr()))
                }),
            ),
            (T::KwScreen, screen.clone()),
            (T::KwResolution, screen),
            (
                T::KwWindow,
                numbers(
                    exactly("window", "min x, max x, min y and max y in pixels", 4),
                    |a| {
                        ItemKind::Window(Box::new(Window {
                            min_x: a.expr(),
                            max_x: a.expr(),
                            min_y: a.expr(),
                            max_y: a.expr(),
                        }))
                    },
                ),
            ),
            (
                T::KwCrop,
                numbers(
                    exactly("crop", "left, right, bottom and top, from 0 to 1", 4),
                    |a| {
                        ItemKind::Crop(Box::new(Crop {
                            left: a.expr(),
                            right: a.expr(),
                            bottom: a.expr(),
                            top: a.expr(),
                        }))
                    },
                ),
            ),
            (T::KwReport, report),
            (
                T::KwMaxdepth,
                scalar("maxdepth", "the maximum ray depth", |a| {
                    ItemKind::Maxdepth(Box::new(a.expr()))
                }),
            ),
            (T::KwSample, sample),
            (T::KwFilter, filter),
            (
                T::KwContrast,
                vector(
                    "contrast",
                    "the red, green and blue contrast thresholds",
                    |a| ItemKind::Contrast(Box::new(a.vector())),
                ),
            ),
            (
                T::KwCutoff,
                numbers(one_of_counts("cutoff", INTENSITY, &[1, 3]), |a| {
                    ItemKind::Cutoff(Box::new(if a.remaining() == 1 {
                        Intensity::Grey(a.expr())
                    } else {
                        Intensity::Color(a.vector())
                    }))
                }),
            ),
            (
                T::KwBackground,
                vector("background", COLOR, |a| {
                    ItemKind::Background(Box::new(a.vector()))
                }),
            ),
            (
                T::KwShadowtransp,
                just(T::KwShadowtransp).to(ItemKind::Shadowtransp).boxed(),
            ),
            (
                T::KwOutfile,
                just(T::KwOutfile)
                    .ignore_then(self.filename())
                    .map(|file| ItemKind::Outfile(Box::new(file)))
                    .boxed(),
            ),
            (
                T::KwFrames,
                scalar("frames", "the number of frames", |a| {
                    ItemKind::Frames(Box::new(a.expr()))
                }),
            ),
            (
                T::KwStarttime,
                scalar("starttime", "the start time", |a| {
                    ItemKind::Starttime(Box::new(a.expr()))
                }),
            ),
            (
                T::KwShutter,
                scalar("shutter", "the shutter open time", |a| {
                    ItemKind::Shutter(Box::new(a.expr()))
                }),
            ),
            (
                T::KwFramelength,
                scalar("framelength", "the length of a frame", |a| {
                    ItemKind::Framelength(Box::new(a.expr()))
                }),
            ),
            (
                T::KwPrint,
                scalar("print", "a value", |a| ItemKind::Print(Box::new(a.expr()))),
            ),
            (T::KwDefine, define),
            (T::KwLight, self.light()),
            (T::KwAtmosphere, self.atmosphere()),
        ]
    }
}

impl<'s> Grammar<'s> {
    /// `surface` and `applysurf`: allowed at the top level and in
    /// aggregates, as `name` is.
    pub fn definitions(&self) -> Vec<(T, P<'s, ItemKind>)> {
        vec![
            (
                T::KwSurface,
                just(T::KwSurface)
                    .ignore_then(self.new_name("a surface"))
                    .then(self.surface().or_not())
                    .map(|(name, surface)| {
                        ItemKind::SurfaceDef(Box::new(SurfaceDef { name, surface }))
                    })
                    .boxed(),
            ),
            (
                T::KwApplysurf,
                just(T::KwApplysurf)
                    .ignore_then(self.surface())
                    .map(|surface| ItemKind::ApplySurf(Box::new(surface)))
                    .boxed(),
            ),
        ]
    }
}
