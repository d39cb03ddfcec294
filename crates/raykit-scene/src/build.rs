//! Reading a syntax tree into a scene: one pass over the items in file
//! order, then a settling step once every option is known.

use glam::DVec3;
use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, ItemKind};
use raykit_span::Span;

use crate::convention::Defaults;
use crate::eval::{
    self, literal, AnimValue, Compiled, Fault, Function, Lookup, Op, Resolve, TimeEnv, VarId,
    Variable,
};
use crate::names::{NameKind, Scope, Target};
use crate::objects::{Block, NodeId};
use crate::surfaces::Attribute;
use crate::{BuildOptions, Scene, SceneBuild};

pub(crate) struct Builder {
    pub defaults: &'static Defaults,
    pub scope: Scope,
    pub diagnostics: Vec<Diagnostic>,
    pub scene: Scene,
    pub max_nesting: u32,
    /// The world, then the aggregates open inside it, innermost last.
    pub blocks: Vec<Block>,
    /// The children of every open block, the innermost block's last. One
    /// vector for all, kept from aggregate to aggregate, instead of one a
    /// block that grows by doubling: each size would be fresh memory.
    pub children: Vec<NodeId>,
    /// How deep the reader is inside an aggregate left out for nesting
    /// too deep; 0 when it is not.
    pub left_out: usize,
    /// The first and the last item at the top level.
    pub top_level: Option<(Span, Span)>,
    /// The nodes with a transform or a texture, whose animated values are
    /// settled at the end: a large scene's nodes mostly have neither, and
    /// the end is on the check's one thread alone.
    pub decorated: Vec<NodeId>,
    /// Scratch space for compiling and running expressions.
    ops: Vec<Op>,
    stack: Vec<f64>,
}

impl Builder {
    pub(crate) fn new(options: &BuildOptions) -> Self {
        Builder {
            defaults: Defaults::of(options.convention),
            scope: Scope::new(options.record_every_use),
            diagnostics: Vec::new(),
            scene: Scene::new(options),
            max_nesting: options.max_nesting.min(crate::objects::MAX_NESTING),
            blocks: vec![Block::world()],
            children: Vec::new(),
            left_out: 0,
            top_level: None,
            decorated: Vec::new(),
            ops: Vec::new(),
            stack: Vec::new(),
        }
    }

    /// Options, the camera, lights, the atmosphere and variables: every
    /// item that is not about objects.
    pub(crate) fn item(&mut self, item: &ast::Item) {
        match &item.kind {
            kind if kind.is_camera() => self.camera_item(item),
            ItemKind::Light(light) => self.light(light, item),
            ItemKind::Atmosphere(atmosphere) => self.atmosphere(atmosphere, item),
            ItemKind::Define { name, value } => self.define(name, value, item),
            // Objects and surfaces are read by `read_item`; invalid items
            // have been reported by the parser.
            ItemKind::SurfaceDef(_)
            | ItemKind::ApplySurf(_)
            | ItemKind::NameDef(_)
            | ItemKind::Instance(_)
            | ItemKind::Invalid => {}
            _ => self.render_item(item),
        }
    }

    fn define(&mut self, name: &ast::Name, value: &ast::Expr, item: &ast::Item) {
        // The value is read first: `define x (x + 1)` sees the earlier x.
        let value = self.anim(value);
        if eval::PREDEFINED_VARIABLES.contains(&&*name.text)
            || Function::from_name(&name.text).is_some()
        {
            self.diagnostics.push(
                Diagnostic::error(
                    "duplicate-definition",
                    name.span,
                    format!("`{}` is predefined and cannot be defined", name.text),
                )
                .with_note(format!(
                    "rayshade 4.0 stops here with \"Symbol {} redefined\"",
                    name.text
                )),
            );
            return;
        }
        let id = VarId(self.scene.variables.len() as u32);
        self.scene.variables.push(Variable {
            name: name.text.clone(),
            span: name.span,
            item: item.span,
            value,
        });
        if let Some(previous) = self.scope.define(name, item.span, Target::Variable(id)) {
            let previous = self.scope.index.definition(previous).span;
            self.diagnostics.push(
                Diagnostic::error(
                    "duplicate-definition",
                    name.span,
                    format!("variable `{}` is defined again", name.text),
                )
                .with_label("defined again here")
                .with_related(previous, "first defined here")
                .with_note(format!(
                    "rayshade 4.0 stops here with \"Symbol {} redefined\"; raykit uses the new value from here on",
                    name.text
                )),
            );
        }
    }

    /// A number where rayshade needs a constant (`Expr` in GRAMMAR.md).
    /// Inlined for the common case, a finite literal: a large scene's
    /// numbers are nearly all of them.
    #[inline]
    pub(crate) fn number(&mut self, expr: &ast::Expr, what: &str) -> f64 {
        match literal(expr) {
            Some(value) if value.is_finite() => value,
            _ => self.number_out_of_line(expr, what),
        }
    }

    #[inline(never)]
    fn number_out_of_line(&mut self, expr: &ast::Expr, what: &str) -> f64 {
        if let Some(value) = literal(expr) {
            return self.finite(value, expr.span);
        }
        let Some(compiled) = self.compile(expr) else {
            return f64::NAN;
        };
        if let Some(cause) = compiled.varies_because_of {
            self.diagnostics.push(
                Diagnostic::error(
                    "varies-with-time",
                    expr.span,
                    format!("`{what}` cannot vary with time; only transforms and `define` may"),
                )
                .with_label("this must be a constant")
                .with_related(cause, "this varies with time")
                .with_note("rayshade 4.0 stops here with \"Illegal expression use\""),
            );
            return f64::NAN;
        }
        self.run_constant(expr.span)
    }

    /// A transform argument or `define` value (`AnimExpr`): may vary with
    /// time, in which case its program is kept and its value is settled
    /// when the file has been read.
    pub(crate) fn anim(&mut self, expr: &ast::Expr) -> AnimValue {
        if let Some(value) = literal(expr) {
            return AnimValue::constant(self.finite(value, expr.span));
        }
        let Some(compiled) = self.compile(expr) else {
            return AnimValue::constant(f64::NAN);
        };
        if compiled.varies_because_of.is_some() {
            return AnimValue {
                value: f64::NAN,
                expr: Some(self.scene.exprs.add(&self.ops)),
            };
        }
        AnimValue::constant(self.run_constant(expr.span))
    }

    /// A number truncated to an integer (`IExpr`), as C's `(int)` does.
    pub(crate) fn integer(&mut self, expr: &ast::Expr, what: &str) -> i32 {
        let value = self.number(expr, what);
        if value.is_nan() {
            return 0;
        }
        let truncated = value.trunc();
        if truncated < f64::from(i32::MIN) || truncated > f64::from(i32::MAX) {
            self.diagnostics.push(
                Diagnostic::error(
                    "integer-out-of-range",
                    expr.span,
                    format!("`{what}` needs a whole number that fits in 32 bits, not {value}"),
                )
                .with_note("rayshade 4.0 truncates it to an int; the result is undefined"),
            );
        }
        truncated as i32
    }

    pub(crate) fn vector(&mut self, vector: &ast::Vector, what: &str) -> DVec3 {
        let [x, y, z] = &vector.0;
        DVec3::new(
            self.number(x, what),
            self.number(y, what),
            self.number(z, what),
        )
    }

    /// One number means grey.
    pub(crate) fn intensity(&mut self, intensity: &ast::Intensity, what: &str) -> DVec3 {
        match intensity {
            ast::Intensity::Grey(e) => DVec3::splat(self.number(e, what)),
            ast::Intensity::Color(c) => self.vector(c, what),
        }
    }

    pub(crate) fn warn(
        &mut self,
        code: &'static str,
        span: Span,
        message: impl Into<String>,
        note: &str,
    ) {
        self.diagnostics
            .push(Diagnostic::warning(code, span, message).with_note(note));
    }

    fn compile(&mut self, expr: &ast::Expr) -> Option<Compiled> {
        let mut variables = Variables {
            scope: &mut self.scope,
            variables: &self.scene.variables,
            diagnostics: &mut self.diagnostics,
        };
        let compiled = eval::compile(expr, &mut variables, &mut self.ops);
        compiled.ok.then_some(compiled)
    }

    /// Runs the program just compiled, known not to vary.
    fn run_constant(&mut self, span: Span) -> f64 {
        match eval::run(&self.ops, &TimeEnv::timeless(), &mut self.stack) {
            Ok(value) => self.finite(value, span),
            Err(Fault::ModuloByZero) => {
                self.diagnostics.push(
                    Diagnostic::error(
                        "division-by-zero",
                        span,
                        "the right side of `%` is 0 once truncated to an integer",
                    )
                    .with_note("rayshade 4.0 dies of a floating-point exception here"),
                );
                f64::NAN
            }
        }
    }

    fn finite(&mut self, value: f64, span: Span) -> f64 {
        if !value.is_finite() {
            let what = if value.is_nan() {
                "not a number"
            } else {
                "infinite"
            };
            self.diagnostics.push(Diagnostic::warning(
                "not-a-finite-number",
                span,
                format!("this number is {what}"),
            ));
        }
        value
    }

    /// Settles what depends on the whole file: animated values at the
    /// build's frame, indices of refraction left to the atmosphere, and
    /// the uses of names that were never defined.
    pub(crate) fn finish(mut self) -> SceneBuild {
        self.scene.world = self.world();
        let scene = &mut self.scene;
        scene.animation.time = scene.animation.frame_start(scene.animation.frame);
        let env = scene.environment(scene.animation.frame, scene.animation.time);
        let Scene {
            variables,
            nodes,
            camera,
            exprs,
            ..
        } = scene;
        for (i, variable) in variables.iter_mut().enumerate() {
            variable.value.value = env.variable(VarId(i as u32));
        }
        let stack = &mut self.stack;
        for &id in &self.decorated {
            let Some(decorations) = nodes[id.0 as usize].decorations.as_deref_mut() else {
                continue;
            };
            let textures = decorations.textures.iter_mut();
            let texture_transforms = textures.filter_map(|t| t.transform.as_deref_mut());
            for transform in decorations.transform.iter_mut().chain(texture_transforms) {
                transform.settle(exprs, &env, stack);
            }
        }
        if let Some(transform) = camera.eye_transform.as_deref_mut() {
            transform.settle(exprs, &env, stack);
        }
        if self.defaults.unset_index_is_atmosphere {
            let index = scene.atmosphere.index.value;
            for surface in &mut scene.surfaces {
                if surface.written_at(Attribute::Index).is_none() {
                    surface.attributes.index = index;
                }
            }
        }
        let names = self.scope.finish(&mut self.diagnostics);
        self.diagnostics
            .sort_by_key(|d| (d.span.file, d.span.start));
        SceneBuild {
            scene: self.scene,
            diagnostics: self.diagnostics,
            names,
        }
    }
}

/// The variables an expression sees while the file is read.
struct Variables<'b> {
    scope: &'b mut Scope,
    variables: &'b [Variable],
    diagnostics: &'b mut Vec<Diagnostic>,
}

impl Resolve for Variables<'_> {
    fn variable(&mut self, name: &ast::Name) -> Lookup {
        match self.scope.lookup(NameKind::Variable, name) {
            Some(Target::Variable(id)) => {
                let value = self.variables[id.0 as usize].value;
                if value.varies() {
                    Lookup::Varying(id)
                } else {
                    Lookup::Number(value.value)
                }
            }
            _ => Lookup::Missing,
        }
    }

    fn is_variable(&self, name: &str) -> bool {
        self.scope.is_defined(NameKind::Variable, name)
    }

    fn report(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }
}

/// An item's keyword, for messages.
pub(crate) fn keyword(kind: &ItemKind) -> &'static str {
    match kind {
        ItemKind::Eyep { .. } => "eyep",
        ItemKind::Lookp(_) => "lookp",
        ItemKind::Up(_) => "up",
        ItemKind::Fov { .. } => "fov",
        ItemKind::Aperture(_) => "aperture",
        ItemKind::Focaldist(_) => "focaldist",
        ItemKind::Eyesep(_) => "eyesep",
        ItemKind::Screen { .. } => "screen",
        ItemKind::Window { .. } => "window",
        ItemKind::Crop { .. } => "crop",
        ItemKind::Report { .. } => "report",
        ItemKind::Maxdepth(_) => "maxdepth",
        ItemKind::Sample { .. } => "sample",
        ItemKind::Filter { .. } => "filter",
        ItemKind::Contrast(_) => "contrast",
        ItemKind::Cutoff(_) => "cutoff",
        ItemKind::Background(_) => "background",
        ItemKind::Shadowtransp => "shadowtransp",
        ItemKind::Outfile(_) => "outfile",
        ItemKind::Frames(_) => "frames",
        ItemKind::Starttime(_) => "starttime",
        ItemKind::Shutter(_) => "shutter",
        ItemKind::Framelength(_) => "framelength",
        ItemKind::Print(_) => "print",
        ItemKind::Define { .. } => "define",
        ItemKind::Light(_) => "light",
        ItemKind::Atmosphere(_) => "atmosphere",
        ItemKind::SurfaceDef(_) => "surface",
        ItemKind::ApplySurf(_) => "applysurf",
        ItemKind::NameDef(_) => "name",
        ItemKind::Instance(_) | ItemKind::Invalid => "object",
    }
}
