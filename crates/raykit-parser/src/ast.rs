//! The typed syntax tree. Every node keeps the span it was read from (where
//! the user sees it: for macro output, the macro use). Values are as
//! written; names are not resolved here (that is the scene model's job).
//! Items that could not be read are kept as `Invalid` where dropping them
//! would make later stages report false errors.

use raykit_span::Span;
pub use smol_str::SmolStr;

#[derive(Clone, PartialEq, Debug, Default)]
pub struct File {
    pub items: Vec<Item>,
}

/// A name or a file name, as written. Its text is kept inline when short,
/// as nearly every name is: a scene names a surface on each of its
/// objects, and a heap allocation each would cost as much as reading the
/// object's numbers.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Name {
    pub text: SmolStr,
    pub span: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum UnaryOp {
    Neg,
    Plus,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    Pow,
}

/// A numeric argument: a signed number, or a parenthesised expression and
/// everything inside it.
#[derive(Clone, PartialEq, Debug)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum ExprKind {
    Number(f64),
    /// A name inside parentheses: a `define` variable or a builtin
    /// (`pi`, `dtor`, `rtod`, `time`, `frame`).
    Var(Box<Name>),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<[Expr; 2]>),
    /// `sin(x)`, `hypot(a, b)`, `linear(t0, v0, t1, v1)`, ...
    Call(Box<Call>),
    Paren(Box<Expr>),
    /// Could not be read; a diagnostic has been reported.
    Invalid,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Call {
    pub function: Name,
    pub args: Vec<Expr>,
}

/// Three numbers: a point, a direction or a colour.
#[derive(Clone, PartialEq, Debug)]
pub struct Vector(pub [Expr; 3]);

pub type Color = Vector;

impl Vector {
    pub fn span(&self) -> Span {
        self.0[0].span.join(self.0[2].span)
    }
}

/// A light's or cutoff's brightness: one number means grey.
#[derive(Clone, PartialEq, Debug)]
pub enum Intensity {
    Grey(Expr),
    Color(Color),
}

#[derive(Clone, PartialEq, Debug)]
pub struct Item {
    pub kind: ItemKind,
    /// The leading keyword (`sphere`, `fov`, ...).
    pub keyword: Span,
    pub span: Span,
}

/// What an item says. Every payload larger than two pointers is boxed: a
/// large scene is a long vector of items, nearly all of them objects, and
/// each would otherwise take the size of the largest setting.
#[derive(Clone, PartialEq, Debug)]
pub enum ItemKind {
    Eyep(Box<Eyep>),
    Lookp(Box<Vector>),
    Up(Box<Vector>),
    Fov {
        horizontal: Box<Expr>,
        vertical: Option<Box<Expr>>,
    },
    Aperture(Box<Expr>),
    Focaldist(Box<Expr>),
    Eyesep(Box<Expr>),
    /// `screen` or its synonym `resolution`.
    Screen {
        x: Box<Expr>,
        y: Box<Expr>,
    },
    Window(Box<Window>),
    Crop(Box<Crop>),
    Report(Box<Report>),
    Maxdepth(Box<Expr>),
    /// `jitter`: Some(true), `nojitter`: Some(false).
    Sample {
        samples: Box<Expr>,
        jitter: Option<bool>,
    },
    Filter {
        kind: FilterKind,
        width: Option<Box<Expr>>,
    },
    Contrast(Box<Color>),
    Cutoff(Box<Intensity>),
    Background(Box<Color>),
    Shadowtransp,
    Outfile(Box<Name>),
    Frames(Box<Expr>),
    Starttime(Box<Expr>),
    Shutter(Box<Expr>),
    Framelength(Box<Expr>),
    Print(Box<Expr>),
    Define {
        name: Box<Name>,
        value: Box<Expr>,
    },
    Light(Box<Light>),
    Atmosphere(Box<Atmosphere>),
    SurfaceDef(Box<SurfaceDef>),
    ApplySurf(Box<Surface>),
    NameDef(Box<NameDef>),
    Instance(Box<Instance>),
    /// An item that could not be read; a diagnostic has been reported.
    Invalid,
}

impl ItemKind {
    /// `eyep`, `lookp`, `up`, `fov`, `aperture`, `focaldist`, `eyesep`.
    pub fn is_camera(&self) -> bool {
        matches!(
            self,
            ItemKind::Eyep { .. }
                | ItemKind::Lookp(_)
                | ItemKind::Up(_)
                | ItemKind::Fov { .. }
                | ItemKind::Aperture(_)
                | ItemKind::Focaldist(_)
                | ItemKind::Eyesep(_)
        )
    }
}

/// `eyep X Y Z` and the transforms written after it (which rayshade
/// ignores).
#[derive(Clone, PartialEq, Debug)]
pub struct Eyep {
    pub position: Vector,
    pub transforms: Vec<Transform>,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Window {
    pub min_x: Expr,
    pub max_x: Expr,
    pub min_y: Expr,
    pub max_y: Expr,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Crop {
    pub left: Expr,
    pub right: Expr,
    pub bottom: Expr,
    pub top: Expr,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Report {
    pub verbose: bool,
    pub quiet: bool,
    pub lines: Option<Expr>,
    pub file: Option<Name>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum FilterKind {
    Box,
    Gauss,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Light {
    pub intensity: Intensity,
    pub kind: LightKind,
    /// The light type keyword (`point`, `spot`, ...).
    pub kind_span: Span,
    pub noshadow: bool,
}

#[derive(Clone, PartialEq, Debug)]
pub enum LightKind {
    Ambient,
    Point {
        position: Vector,
    },
    Directional {
        direction: Vector,
    },
    Extended {
        radius: Expr,
        position: Vector,
    },
    Spot {
        from: Vector,
        to: Vector,
        falloff: Expr,
        angles: Option<(Expr, Expr)>,
    },
    Area {
        corner: Vector,
        u_corner: Vector,
        u_samples: Expr,
        v_corner: Vector,
        v_samples: Expr,
    },
}

/// `surface NAME [Surface]`.
#[derive(Clone, PartialEq, Debug)]
pub struct SurfaceDef {
    pub name: Name,
    pub surface: Option<Surface>,
}

/// A surface where one is used: a named one, `cursurf`, or inline
/// components, each optionally modified by the components that follow.
#[derive(Clone, PartialEq, Debug)]
pub struct Surface {
    pub base: SurfaceBase,
    pub components: Box<[SurfaceComponent]>,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum SurfaceBase {
    Named(Name),
    Cursurf(Span),
    Inline,
}

#[derive(Clone, PartialEq, Debug)]
pub struct SurfaceComponent {
    pub kind: SurfaceComponentKind,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum SurfaceComponentKind {
    Ambient(Color),
    Diffuse(Color),
    Specular(Color),
    Body(Color),
    Specpow(Expr),
    /// `reflect` or `reflective`.
    Reflect(Expr),
    /// `transp` or `transparent`.
    Transp(Expr),
    Index(Expr),
    Extinct(Expr),
    /// `translu` or `translucency`: strength, colour, specular exponent.
    Translu {
        strength: Expr,
        color: Color,
        specpow: Expr,
    },
    Noshadow,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Atmosphere {
    pub index: Option<Expr>,
    pub effects: Vec<Effect>,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Effect {
    pub kind: EffectKind,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum EffectKind {
    Mist {
        color: Color,
        thinness: Color,
        zero: Expr,
        scale: Expr,
    },
    Fog {
        color: Color,
        thinness: Color,
    },
    Fogdeck {
        altitude: Expr,
        offset: Expr,
        scale: Vector,
        chaos_scale: Expr,
        octaves: Expr,
        color: Color,
        thinness: Color,
    },
}

/// `name NAME Instance`: defines a named object, which is not drawn itself.
#[derive(Clone, PartialEq, Debug)]
pub struct NameDef {
    pub name: Name,
    pub instance: Instance,
}

/// An object with the transforms and textures written after it.
#[derive(Clone, PartialEq, Debug)]
pub struct Instance {
    pub object: Object,
    pub transforms: Box<[Transform]>,
    pub textures: Box<[Texture]>,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Object {
    pub kind: ObjectKind,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum ObjectKind {
    Primitive {
        surface: Option<Surface>,
        primitive: Primitive,
    },
    Aggregate(Aggregate),
    /// `object [Surface] NAME`: an instance of a named object.
    Reference {
        surface: Option<Surface>,
        name: Box<Name>,
    },
    /// A primitive whose arguments could not be read; its surface is kept
    /// so that the surface still counts as used.
    Invalid {
        surface: Option<Surface>,
    },
}

#[derive(Clone, PartialEq, Debug)]
pub struct Aggregate {
    pub kind: AggregateKind,
    /// Only surface definitions, `applysurf`, named objects and instances.
    pub items: Vec<Item>,
    /// The `end` keyword; `None` when the file ended first.
    pub end: Option<Span>,
}

/// Nested aggregates are taken apart one by one: dropping them as a
/// whole would recurse once per level, and a scene may nest thousands.
impl Drop for Aggregate {
    fn drop(&mut self) {
        let mut pending = std::mem::take(&mut self.items);
        while let Some(mut item) = pending.pop() {
            let instance = match &mut item.kind {
                ItemKind::Instance(instance) => &mut **instance,
                ItemKind::NameDef(definition) => &mut definition.instance,
                _ => continue,
            };
            if let ObjectKind::Aggregate(aggregate) = &mut instance.object.kind {
                pending.append(&mut aggregate.items);
            }
        }
    }
}

#[derive(Clone, PartialEq, Debug)]
pub enum AggregateKind {
    List,
    /// The voxel counts along x, y and z.
    Grid(Box<[Expr; 3]>),
    Union,
    Intersect,
    Difference,
}

/// Every payload is boxed: a scene holds many primitives of one kind, and
/// each would otherwise take the size of the largest kind.
#[derive(Clone, PartialEq, Debug)]
pub enum Primitive {
    Sphere(Box<SphereData>),
    Box(Box<BoxCorners>),
    Plane(Box<PlaneData>),
    Disc(Box<DiscData>),
    Cylinder(Box<CylinderData>),
    Cone(Box<ConeData>),
    Torus(Box<TorusData>),
    /// Flat triangle.
    Triangle {
        vertices: Box<[Vector; 3]>,
    },
    /// Phong-shaded triangle: a vertex and a normal, three times.
    PhongTriangle {
        vertices: Box<[(Vector, Vector); 3]>,
    },
    /// Vertex, normal and (u, v), three times.
    TriangleUv {
        vertices: Box<[UvVertex; 3]>,
    },
    /// `polygon` or `poly`.
    Polygon {
        vertices: Box<[Vector]>,
    },
    Blob(Box<BlobData>),
    Heightfield {
        file: Box<Name>,
    },
}

#[derive(Clone, PartialEq, Debug)]
pub struct BlobData {
    pub threshold: Expr,
    pub elements: Vec<BlobElement>,
}

#[derive(Clone, PartialEq, Debug)]
pub struct SphereData {
    pub radius: Expr,
    pub center: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct BoxCorners {
    pub low: Vector,
    pub high: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct PlaneData {
    pub point: Vector,
    pub normal: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct DiscData {
    pub radius: Expr,
    pub center: Vector,
    pub normal: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct CylinderData {
    pub radius: Expr,
    pub base: Vector,
    pub apex: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct ConeData {
    pub base_radius: Expr,
    pub base: Vector,
    pub apex_radius: Expr,
    pub apex: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct TorusData {
    pub swept_radius: Expr,
    pub tube_radius: Expr,
    pub center: Vector,
    pub up: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct UvVertex {
    pub position: Vector,
    pub normal: Vector,
    pub uv: [Expr; 2],
}

#[derive(Clone, PartialEq, Debug)]
pub struct BlobElement {
    pub strength: Expr,
    pub radius: Expr,
    pub center: Vector,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Transform {
    pub kind: TransformKind,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum TransformKind {
    Translate(Vector),
    Scale(Vector),
    /// Axis, then the angle in degrees.
    Rotate {
        axis: Vector,
        angle: Expr,
    },
    /// A 3x3 matrix row by row, and an optional translation.
    Matrix {
        rows: Box<[Expr; 9]>,
        translation: Option<Box<Vector>>,
    },
}

#[derive(Clone, PartialEq, Debug)]
pub struct Texture {
    pub kind: TextureKind,
    /// The texture type keyword (`checker`, `image`, ...).
    pub keyword: Span,
    pub transforms: Vec<Transform>,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum TextureKind {
    Checker(Surface),
    Blotch {
        blend: Expr,
        surface: Surface,
    },
    Bump {
        scale: Expr,
    },
    Marble {
        colormap: Option<Name>,
    },
    Fbm {
        offset: Expr,
        scale: Expr,
        h: Expr,
        lambda: Expr,
        octaves: Expr,
        threshold: Expr,
        colormap: Option<Name>,
    },
    FbmBump {
        offset: Expr,
        scale: Expr,
        h: Expr,
        lambda: Expr,
        octaves: Expr,
    },
    Wood,
    Gloss {
        glossiness: Expr,
    },
    Cloud {
        scale: Expr,
        h: Expr,
        lambda: Expr,
        octaves: Expr,
        cthresh: Expr,
        lthresh: Expr,
        transcale: Expr,
    },
    Sky {
        scale: Expr,
        h: Expr,
        lambda: Expr,
        octaves: Expr,
        cthresh: Expr,
        lthresh: Expr,
    },
    Stripe {
        surface: Surface,
        width: Expr,
        bump: Expr,
        mapping: Option<Mapping>,
    },
    Windy {
        scale: Expr,
        wind_scale: Expr,
        chaos_scale: Expr,
        bump_scale: Expr,
        octaves: Expr,
        tscale: Expr,
        hscale: Expr,
        offset: Expr,
    },
    Mount {
        colormap: Name,
        turbulence: Expr,
        slope: Expr,
    },
    Image {
        file: Name,
        options: Vec<ImageOption>,
    },
    /// A texture whose arguments could not be read.
    Invalid,
}

#[derive(Clone, PartialEq, Debug)]
pub struct ImageOption {
    pub kind: ImageOptionKind,
    pub keyword: Span,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub enum ImageOptionKind {
    Component(Component),
    /// Note the order: high first.
    Range {
        high: Expr,
        low: Expr,
    },
    Smooth,
    Textsurf(Surface),
    Tile {
        u: Expr,
        v: Expr,
    },
    Map(Mapping),
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Component {
    Ambient,
    Diffuse,
    Body,
    Specular,
    Reflect,
    Transp,
    Specpow,
    Bump,
    Index,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Mapping {
    pub kind: MappingKind,
    /// Origin, up (v) axis, u axis; only for the three projections.
    pub axes: Option<Box<[Vector; 3]>>,
    pub span: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum MappingKind {
    Uv,
    Spherical,
    Cylindrical,
    Planar,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A large scene is a vector of items, nearly all instances: these
    /// sizes are most of the check's peak memory (see the README's
    /// benchmarks), so growing them must be a decision.
    #[test]
    fn the_tree_stays_narrow() {
        assert_eq!(std::mem::size_of::<Item>(), 48);
        assert_eq!(std::mem::size_of::<Instance>(), 152);
        assert_eq!(std::mem::size_of::<Primitive>(), 24);
    }
}
