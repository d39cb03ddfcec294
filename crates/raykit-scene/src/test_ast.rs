//! Small constructors for syntax trees, for tests that do not go through
//! the parser. Every node gets a span of its own, in the order made, so
//! that tests can tell nodes apart by span.

use std::cell::Cell;

use raykit_parser::ast::*;
use raykit_span::{FileId, Span};

thread_local! {
    static NEXT_OFFSET: Cell<u32> = const { Cell::new(0) };
}

pub fn span() -> Span {
    NEXT_OFFSET.with(|next| {
        let start = next.get();
        next.set(start + 2);
        Span::new(FileId(0), start, start + 1)
    })
}

pub fn name(text: &str) -> Name {
    Name {
        text: text.into(),
        span: span(),
    }
}

fn expr(kind: ExprKind) -> Expr {
    Expr { kind, span: span() }
}

pub fn num(value: f64) -> Expr {
    expr(ExprKind::Number(value))
}

pub fn var(text: &str) -> Expr {
    paren(expr(ExprKind::Var(Box::new(name(text)))))
}

pub fn neg(inner: Expr) -> Expr {
    expr(ExprKind::Unary(UnaryOp::Neg, Box::new(inner)))
}

pub fn paren(inner: Expr) -> Expr {
    expr(ExprKind::Paren(Box::new(inner)))
}

pub fn bin(op: BinaryOp, a: Expr, b: Expr) -> Expr {
    paren(expr(ExprKind::Binary(op, Box::new([a, b]))))
}

pub fn call(function: &str, args: Vec<Expr>) -> Expr {
    paren(expr(ExprKind::Call(Box::new(Call {
        function: name(function),
        args,
    }))))
}

pub fn vector(x: f64, y: f64, z: f64) -> Vector {
    Vector([num(x), num(y), num(z)])
}

pub fn item(kind: ItemKind) -> Item {
    Item {
        kind,
        keyword: span(),
        span: span(),
    }
}

pub fn file(items: Vec<Item>) -> File {
    File { items }
}

/// A surface made of components alone.
pub fn inline(components: Vec<SurfaceComponentKind>) -> Surface {
    surface(SurfaceBase::Inline, components)
}

pub fn named(text: &str) -> Surface {
    surface(SurfaceBase::Named(name(text)), Vec::new())
}

pub fn surface(base: SurfaceBase, components: Vec<SurfaceComponentKind>) -> Surface {
    Surface {
        base,
        components: components
            .into_iter()
            .map(|kind| SurfaceComponent {
                kind,
                keyword: span(),
                span: span(),
            })
            .collect(),
        span: span(),
    }
}

pub fn diffuse(r: f64, g: f64, b: f64) -> SurfaceComponentKind {
    SurfaceComponentKind::Diffuse(vector(r, g, b))
}

pub fn surface_def(text: &str, surface: Option<Surface>) -> Item {
    item(ItemKind::SurfaceDef(Box::new(SurfaceDef {
        name: name(text),
        surface,
    })))
}

pub fn applysurf(surface: Surface) -> Item {
    item(ItemKind::ApplySurf(Box::new(surface)))
}

pub fn define(text: &str, value: Expr) -> Item {
    item(ItemKind::Define {
        name: Box::new(name(text)),
        value: Box::new(value),
    })
}

pub fn object(kind: ObjectKind) -> Object {
    Object {
        kind,
        keyword: span(),
        span: span(),
    }
}

pub fn instance(object: Object, transforms: Vec<Transform>) -> Instance {
    Instance {
        object,
        transforms: transforms.into_boxed_slice(),
        textures: Box::default(),
    }
}

pub fn sphere(surface: Option<Surface>, radius: f64, center: [f64; 3]) -> Object {
    object(ObjectKind::Primitive {
        surface,
        primitive: Primitive::Sphere(Box::new(SphereData {
            radius: num(radius),
            center: vector(center[0], center[1], center[2]),
        })),
    })
}

pub fn aggregate(kind: AggregateKind, items: Vec<Item>) -> Object {
    object(ObjectKind::Aggregate(Aggregate {
        kind,
        items,
        end: Some(span()),
    }))
}

pub fn reference(surface: Option<Surface>, text: &str) -> Object {
    object(ObjectKind::Reference {
        surface,
        name: Box::new(name(text)),
    })
}

pub fn draw(object: Object, transforms: Vec<Transform>) -> Item {
    item(ItemKind::Instance(Box::new(instance(object, transforms))))
}

pub fn name_def(text: &str, object: Object, transforms: Vec<Transform>) -> Item {
    item(ItemKind::NameDef(Box::new(NameDef {
        name: name(text),
        instance: instance(object, transforms),
    })))
}

pub fn transform(kind: TransformKind) -> Transform {
    Transform {
        kind,
        keyword: span(),
        span: span(),
    }
}

pub fn translate(x: Expr, y: Expr, z: Expr) -> Transform {
    transform(TransformKind::Translate(Vector([x, y, z])))
}

pub fn scale(x: f64, y: f64, z: f64) -> Transform {
    transform(TransformKind::Scale(vector(x, y, z)))
}

pub fn rotate(axis: [f64; 3], degrees: Expr) -> Transform {
    transform(TransformKind::Rotate {
        axis: vector(axis[0], axis[1], axis[2]),
        angle: degrees,
    })
}
