//! The scene model: a Rayshade 4.0 file as rayshade understands it.
//!
//! [`build`] turns the parser's syntax tree into a [`Scene`] and the
//! diagnostics found on the way, and a [`NameIndex`] of every definition
//! and use of a name.
//!
//! # One model for two masters
//!
//! The linter wants names, spans and the values as written ("this radius
//! is 0"); a renderer wants them resolved (defaults filled, surfaces
//! shared, transformations composed). The scene is both, at the level of
//! the file: every value is evaluated and every default filled, while
//! everything keeps the span it came from and records whether it was
//! written ([`Setting::set_at`], [`Surface::written_at`]). Surfaces live in
//! an arena and are shared by id; objects form a DAG of nodes in an arena,
//! with named objects stored once however often they are instantiated.
//! What a renderer builds from that — flattened instances, bounding
//! volumes, a BVH — is a lowering step of its own;
//! [`Scene::for_each_primitive_instance`] is its starting point, giving
//! every primitive as drawn with its composed transformation and the
//! surface it is drawn with.
//!
//! Animation is kept, not baked: every transform argument or `define` that
//! varies with time keeps its compiled expression ([`AnimValue`],
//! [`ExprArena`]) next to its value at the frame the scene was built for,
//! so a renderer can evaluate it at any ray time for motion blur
//! ([`Scene::environment`], [`Transform::matrix_at`]).
//!
//! # Where rayshade's documentation and program differ
//!
//! raykit follows the rayshade 4.0 program, whose pictures every scene was
//! tuned by, and keeps the User's Guide's choices beside it;
//! [`BuildOptions::convention`] picks which one fills the scene. The
//! differences are listed in [`convention`]. Both vfov derivations are
//! always in [`View`].
//!
//! # Diagnostics
//!
//! Errors (rayshade 4.0 would stop, or compute garbage):
//! `undefined-name` (with the closest name of the same kind as a fix),
//! `used-before-definition`, `duplicate-definition` (of a variable or a
//! predefined name), `varies-with-time` (time in a value that must be
//! constant), `wrong-argument-count`, `wrong-kind-of-name` (`(sin)`,
//! `x(2)`), `division-by-zero` (`%` by a number below 1), `invalid-index`
//! (atmosphere), `integer-out-of-range`, `nesting-too-deep`.
//! Warnings: `duplicate-definition` (of a surface or object: the later one
//! counts from there on), `repeated-setting`, `csg-operand-count`,
//! `empty-aggregate`, `eyep-transform-ignored`, `degenerate-rotation-axis`,
//! `not-a-finite-number`. Checks of values that rayshade accepts (a zero
//! radius, a degenerate triangle) are the linter's.
//!
//! # Robustness
//!
//! No syntax tree makes the build panic: expressions are compiled and run
//! without recursion, blocks are read with an explicit stack, and objects
//! nested deeper than [`objects::MAX_NESTING`] are left out with an error,
//! so consumers may recurse over the tree. NaN and infinities are kept
//! (and warned about); integers out of range are reported.

pub mod atmosphere;
mod build;
pub mod camera;
pub mod convention;
pub mod data_files;
pub mod eval;
pub mod lights;
pub mod names;
pub mod objects;
pub mod settings;
pub mod surfaces;
pub mod textures;
pub mod transform;

#[cfg(test)]
mod test_ast;
#[cfg(test)]
mod tests;

use glam::DVec3;
use raykit_diagnostics::Diagnostic;
use raykit_parser::{ast, Piece};

pub use atmosphere::{Atmosphere, Effect, EffectKind};
pub use camera::{Camera, View};
pub use convention::{Convention, Defaults, VfovRule};
pub use data_files::DataSearch;
pub use eval::{AnimExprId, AnimValue, ExprArena, TimeEnv, VarId, Variable};
pub use raykit_parser::ast::SmolStr;
/// The kinds a scene's filter, uv mappings and image components take, as
/// written: a renderer reads them here, not from the parser.
pub use raykit_parser::ast::{Component, FilterKind, MappingKind};

/// What [`Scene::evaluate`] found.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Evaluated {
    pub value: f64,
    pub varies: bool,
}
pub use lights::{Light, LightKind};
pub use names::{Definition, DefinitionId, NameIndex, NameKind, Reference, Target};
pub use objects::{
    Aggregate, AggregateKind, BoxCorners, ConeShape, CylinderShape, Decorations, DiscShape,
    NamedObject, Node, NodeId, NodeKind, ObjectId, PlaneShape, Primitive, PrimitiveInstance,
    TorusShape,
};
pub use settings::{Animation, Print, RenderSettings, Setting};
pub use surfaces::{Attribute, Surface, SurfaceAttributes, SurfaceId, SurfaceOrigin};
pub use textures::{Texture, TextureKind};
pub use transform::{StepKind, Transform, TransformStep};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct BuildOptions {
    /// The frame whose moment animated values are evaluated at.
    pub frame: u32,
    pub convention: Convention,
    /// The deepest nesting of objects kept; deeper objects are left out
    /// with an error. At most [`objects::MAX_NESTING`], which consumers
    /// rely on when they recurse over the tree.
    pub max_nesting: u32,
    /// Record every use of a name with its span, for going to definitions,
    /// finding references and renaming. Without it a use that found its
    /// surface or object is only counted on the definition, and a check of
    /// a large scene does not hold a record for each of its objects.
    pub record_every_use: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            frame: 0,
            convention: Convention::default(),
            max_nesting: objects::MAX_NESTING,
            record_every_use: true,
        }
    }
}

#[derive(Clone, Debug)]
pub struct SceneBuild {
    pub scene: Scene,
    pub diagnostics: Vec<Diagnostic>,
    pub names: NameIndex,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Scene {
    pub convention: Convention,
    pub camera: Camera,
    pub render: RenderSettings,
    pub animation: Animation,
    /// Every light in file order, ambient ones included.
    pub lights: Vec<Light>,
    /// The last `light ... ambient`, which is the one used.
    pub ambient_light: Setting<DVec3>,
    /// [`SurfaceId::DEFAULT`] first, then the rest in file order.
    pub surfaces: Vec<Surface>,
    pub objects: Vec<NamedObject>,
    pub nodes: Vec<Node>,
    /// The list of everything instantiated at the top level.
    pub world: NodeId,
    pub atmosphere: Atmosphere,
    pub variables: Vec<Variable>,
    pub exprs: ExprArena,
    pub prints: Vec<Print>,
    /// The keyword of the first item at the top level of each file that
    /// has one there, in the order the files were first met.
    pub first_items: Vec<raykit_span::Span>,
}

/// Reads `file` into a scene.
pub fn build(file: &ast::File, options: &BuildOptions) -> SceneBuild {
    let mut builder = build::Builder::new(options);
    // A large scene is one long vector of nodes: growing it by doubling
    // would leave up to half of it unused.
    builder
        .scene
        .nodes
        .reserve_exact(objects::node_count(&file.items));
    // The tree is walked with a stack of its own: aggregates may nest
    // thousands deep.
    let mut blocks: Vec<(_, Option<(&ast::Item, &ast::Instance)>)> =
        vec![(file.items.iter(), None)];
    while let Some((items, opened_by)) = blocks.last_mut() {
        let Some(item) = items.next() else {
            if let Some((item, instance)) = opened_by.take() {
                builder.close(
                    instance.object.span,
                    item.span,
                    &instance.transforms,
                    &instance.textures,
                );
            }
            blocks.pop();
            continue;
        };
        match objects::aggregate_of(item) {
            Some((instance, aggregate, naming)) => {
                builder.open(
                    &aggregate.kind,
                    instance.object.keyword,
                    item.keyword,
                    naming,
                );
                blocks.push((aggregate.items.iter(), Some((item, instance))));
            }
            None => builder.read_item(item),
        }
    }
    builder.finish()
}

/// Reads a scene from the parser's pieces as they come, so that a large
/// scene can be built without its syntax tree ever being whole.
pub struct SceneBuilder {
    builder: build::Builder,
}

impl SceneBuilder {
    pub fn new(options: &BuildOptions) -> Self {
        SceneBuilder {
            builder: build::Builder::new(options),
        }
    }

    /// Makes room for the objects of a scene of `bytes` bytes of text, at
    /// one per 16 bytes (`sphere 1 0 0 0` and its newline take 15), as
    /// nodes and as children of their aggregates. The pieces come one at
    /// a time, so the objects cannot be counted first, and a vector that
    /// grows by copying holds both copies at once; room that is never
    /// written takes no memory. Room the system will not give is not
    /// taken: the vectors then grow as they must.
    pub fn make_room_for(&mut self, bytes: usize) {
        let _ = self.builder.scene.nodes.try_reserve(bytes / 16);
        let _ = self.builder.children.try_reserve(bytes / 16);
    }

    /// Reads the next piece, in file order.
    pub fn push(&mut self, piece: &Piece) {
        match piece {
            Piece::Item(item) => self.builder.read_item(item),
            Piece::Instance {
                instance,
                keyword,
                span,
            } => self.builder.read_instance(instance, *keyword, *span),
            Piece::Open(opening) => self.builder.open(
                &opening.kind,
                opening.keyword,
                opening.start,
                opening.naming.as_deref(),
            ),
            Piece::Close(closing) => self.builder.close(
                closing.object,
                closing.item,
                &closing.transforms,
                &closing.textures,
            ),
        }
    }

    pub fn finish(self) -> SceneBuild {
        self.builder.finish()
    }
}

impl Scene {
    fn new(options: &BuildOptions) -> Self {
        let defaults = Defaults::of(options.convention);
        Scene {
            convention: options.convention,
            camera: Camera::new(defaults),
            render: RenderSettings::new(defaults),
            animation: Animation::new(defaults, options.frame),
            lights: Vec::new(),
            ambient_light: Setting::default_value(defaults.ambient_light),
            surfaces: vec![Surface {
                name: None,
                origin: SurfaceOrigin::Default,
                attributes: defaults.default_surface,
                written_at: [None; Attribute::COUNT],
                span: Default::default(),
            }],
            objects: Vec::new(),
            nodes: Vec::new(),
            world: NodeId(0),
            atmosphere: Atmosphere::new(defaults.atmosphere_index),
            variables: Vec::new(),
            exprs: ExprArena::default(),
            prints: Vec::new(),
            first_items: Vec::new(),
        }
    }

    pub fn defaults(&self) -> &'static Defaults {
        Defaults::of(self.convention)
    }

    pub fn surface(&self, id: SurfaceId) -> &Surface {
        &self.surfaces[id.0 as usize]
    }

    /// The camera's derived values for this scene's screen and convention.
    pub fn view(&self) -> View {
        self.camera
            .view(self.render.screen.value, self.defaults().vfov_rule)
    }

    /// The lights that shine from somewhere: all but ambient ones.
    pub fn light_sources(&self) -> impl Iterator<Item = &Light> {
        self.lights
            .iter()
            .filter(|light| light.kind != LightKind::Ambient)
    }

    pub fn light_count(&self) -> usize {
        self.light_sources().count()
    }

    /// The directional light rayshade adds when the scene has no light
    /// source of its own.
    pub fn fallback_light(&self) -> Option<Light> {
        if self.light_count() > 0 {
            return None;
        }
        let (intensity, direction) = self.defaults().fallback_light;
        Some(Light {
            kind: LightKind::Directional { direction },
            intensity,
            casts_shadows: true,
            span: Default::default(),
            kind_span: Default::default(),
        })
    }

    /// Every variable's value at `time` during `frame`: what animated
    /// values need to be evaluated there.
    /// The value of an expression of this scene's file at the start of
    /// `frame`, and whether it varies with time; `None` when it cannot be
    /// evaluated (an unknown name, a wrong call). For editors: the build
    /// itself evaluates each expression where it stands.
    pub fn evaluate(&self, expr: &ast::Expr, frame: u32) -> Option<Evaluated> {
        let mut program = Vec::new();
        let mut scope = eval::SceneVariables {
            variables: &self.variables,
        };
        let compiled = eval::compile(expr, &mut scope, &mut program);
        if !compiled.ok {
            return None;
        }
        let env = self.environment(frame, self.animation.frame_start(frame));
        let value = eval::run(&program, &env, &mut Vec::new()).ok()?;
        Some(Evaluated {
            value,
            varies: compiled.varies_because_of.is_some(),
        })
    }

    pub fn environment(&self, frame: u32, time: f64) -> TimeEnv {
        let mut env = TimeEnv::new(
            time,
            f64::from(frame),
            Vec::with_capacity(self.variables.len()),
        );
        let mut stack = Vec::new();
        for variable in &self.variables {
            let value = variable.value.at(&self.exprs, &env, &mut stack);
            env.push_variable(value);
        }
        env
    }
}
