//! Lowering a [`Scene`] to what the tracer intersects: every primitive as
//! drawn, with its transformation composed into one world-to-object
//! matrix, CSG kept as trees of operands, and a BVH over the rest.
//!
//! The scene's node tree is a DAG walked with an explicit stack (it may be
//! thousands deep); only CSG operands are built recursively, and a CSG
//! operand nested deeper than [`MAX_CSG_NESTING`] is left out with an
//! error.

use glam::{DAffine3, DMat3, DVec2, DVec3};
use raykit_diagnostics::Diagnostic;
use raykit_scene::{AggregateKind, NodeId, NodeKind, Scene, SurfaceAttributes, SurfaceId};

use crate::bvh::Bvh;
use crate::ray::{Aabb, Ray, EPSILON};
use crate::shapes::Shape;
use crate::textures::{prepare_texture, TextureUse};

/// The deepest nesting of objects inside a CSG object that is drawn.
pub const MAX_CSG_NESTING: usize = 64;

/// How many moments of an open shutter a moving object is placed at; each
/// ray samples one of them.
pub const MOTION_SLICES: usize = 16;

/// The world-to-object matrix of a transformed primitive.
#[derive(Clone, Debug)]
pub struct Placement {
    pub object_from_world: DAffine3,
    /// The inverse transpose of the object-to-world linear part: takes
    /// normals to the world.
    pub normal_to_world: DMat3,
    /// The object-to-world linear part: takes directions on the surface
    /// (where a uv texture's u grows) to the world.
    pub world_from_object: DMat3,
}

impl Placement {
    /// The placement of an object put in the world by `world_from_object`.
    pub fn of(world_from_object: &DAffine3) -> Placement {
        Placement {
            object_from_world: world_from_object.inverse(),
            normal_to_world: world_from_object.matrix3.inverse().transpose(),
            world_from_object: world_from_object.matrix3,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Leaf {
    pub shape: Shape,
    /// For an object that moves while the shutter is open: its placement
    /// at each of the [`MOTION_SLICES`] moments, instead of `placement`.
    pub motion: Option<Box<[Placement]>>,
    /// In the world; `None` when unbounded. Checked first inside CSG,
    /// where no BVH has culled the ray.
    pub bounds: Option<Aabb>,
    pub placement: Option<Box<Placement>>,
    pub material: u32,
    /// Whether a texture of the material maps by the primitive's uv.
    pub with_uv: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum CsgOp {
    Union,
    Intersect,
    Difference,
}

impl CsgOp {
    pub fn combine(self, in_a: bool, in_b: bool) -> bool {
        match self {
            CsgOp::Union => in_a || in_b,
            CsgOp::Intersect => in_a && in_b,
            CsgOp::Difference => in_a && !in_b,
        }
    }
}

#[derive(Clone, Debug)]
pub enum Object {
    Leaf(Leaf),
    Csg(Box<Csg>),
    /// A list inside a CSG operand: the nearest of its members.
    Group(Members),
}

/// The members of a list inside a CSG operand.
#[derive(Clone, Debug)]
pub enum Members {
    Listed(Box<[Object]>),
    /// At least [`CLUSTERED_LIST`] members, all bounded.
    Clustered(Box<Bvh>),
}

#[derive(Clone, Debug)]
pub struct Csg {
    pub op: CsgOp,
    pub bounds: Option<Aabb>,
    pub operands: [Object; 2],
}

/// A hit in world space.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    /// Outward; of unit length only from [`World::hit`] (an object's own
    /// hits are normalised once, for the nearest).
    pub normal: DVec3,
    pub uv: DVec2,
    /// Where u grows, in the world (only where a texture maps by uv).
    pub u_direction: DVec3,
    pub material: u32,
}

/// How many members a list inside CSG has before its members are
/// searched through a hierarchy: below it, the boxes of the hierarchy cost
/// more than they save.
pub const CLUSTERED_LIST: usize = 12;

/// How many boundary crossings a CSG ray follows before giving up.
const MAX_CSG_STEPS: usize = 256;

impl Object {
    pub fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        match self {
            Object::Leaf(leaf) => leaf.hit(ray, t_min, t_max),
            Object::Group(Members::Clustered(members)) => members.hit(ray, t_min, t_max),
            Object::Group(Members::Listed(members)) => nearest_member(members, ray, t_min, t_max),
            Object::Csg(csg) => csg.hit(ray, t_min, t_max),
        }
    }

    pub fn bounds(&self) -> Option<Aabb> {
        match self {
            Object::Leaf(leaf) => leaf.bounds,
            Object::Group(Members::Listed(members)) => members
                .iter()
                .try_fold(Aabb::EMPTY, |all, m| Some(all.union(m.bounds()?))),
            Object::Group(Members::Clustered(members)) => Some(members.bounds()),
            Object::Csg(csg) => csg.bounds,
        }
    }
}

/// The nearest hit on the members of a list. (Kept out of line, as
/// [`Csg::hit`] is, so that the frequent hit on a leaf does not set up
/// the stack these need.)
#[inline(never)]
fn nearest_member(members: &[Object], ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
    let mut nearest: Option<Hit> = None;
    for member in members {
        let limit = nearest.map_or(t_max, |h| h.t);
        // Leaves, most members, are hit here rather than in another call.
        let hit = match member {
            Object::Leaf(leaf) => leaf.hit(ray, t_min, limit),
            other => other.hit(ray, t_min, limit),
        };
        if hit.is_some() {
            nearest = hit;
        }
    }
    nearest
}

/// Whether `ray` can meet what lies in `bounds` between `t_min` and `t_max`.
fn may_hit(bounds: &Option<Aabb>, ray: &Ray, t_min: f64, t_max: f64) -> bool {
    bounds
        .as_ref()
        .is_none_or(|b| b.hit(ray.origin, ray.inverse_direction, t_min, t_max))
}

/// `object`, or, if it is a large list of bounded members, those members
/// in a hierarchy.
fn clustered(object: Object) -> Object {
    match object {
        Object::Group(Members::Listed(members))
            if members.len() >= CLUSTERED_LIST
                && members
                    .iter()
                    .all(|m| m.bounds().is_some_and(|b| b.is_finite())) =>
        {
            let items = members
                .into_vec()
                .into_iter()
                .map(|m| (m.bounds().expect("bounded").padded(1e-7), m))
                .collect();
            Object::Group(Members::Clustered(Box::new(Bvh::build(items))))
        }
        other => other,
    }
}

impl Csg {
    fn new(op: CsgOp, operands: [Object; 2]) -> Csg {
        let operands = operands.map(clustered);
        let [a, b] = &operands;
        let bounds = match op {
            CsgOp::Union => a.bounds().zip(b.bounds()).map(|(a, b)| a.union(b)),
            CsgOp::Intersect => match (a.bounds(), b.bounds()) {
                (Some(a), Some(b)) => Some(a.intersection(b)),
                (Some(bounds), None) | (None, Some(bounds)) => Some(bounds),
                (None, None) => None,
            },
            CsgOp::Difference => a.bounds(),
        };
        Csg {
            op,
            bounds,
            operands,
        }
    }
}

impl Leaf {
    #[inline]
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        if !may_hit(&self.bounds, ray, t_min, t_max) {
            return None;
        }
        let placement = match &self.motion {
            Some(moments) => moments.get(ray.moment % moments.len()),
            None => self.placement.as_deref(),
        };
        // One call of the shape's hit for both cases, so that it is
        // inlined once.
        let local;
        let traced = match placement {
            Some(placement) => {
                local = ray.transformed(&placement.object_from_world);
                &local
            }
            None => ray,
        };
        let hit = self.shape.hit(traced, t_min, t_max, self.with_uv)?;
        let u_direction = if self.with_uv {
            let local = self.shape.u_direction(traced.at(hit.t));
            placement.map_or(local, |p| p.world_from_object * local)
        } else {
            DVec3::X
        };
        Some(Hit {
            t: hit.t,
            normal: placement.map_or(hit.normal, |p| p.normal_to_world * hit.normal),
            uv: hit.uv,
            u_direction,
            material: self.material,
        })
    }
}

/// A distance just short of a hit at `t`, so that a crossing at `t` is
/// still found from there.
fn before(t: f64) -> f64 {
    t - 1e-9 * (1.0 + t.abs())
}

/// Offers `visit` the crossings of an operand from `from` to `t_max` in
/// order, until it returns false; returns whether it never did.
fn each_crossing_of(
    operand: &Object,
    ray: &Ray,
    from: f64,
    t_max: f64,
    visit: &mut impl FnMut(&Hit) -> bool,
) -> bool {
    let mut from = from;
    for _ in 0..MAX_CSG_STEPS {
        let Some(hit) = operand.hit(ray, from, t_max) else {
            return true;
        };
        if !visit(&hit) {
            return false;
        }
        from = beyond(hit.t);
    }
    true
}

/// The next distance to look beyond a hit at `t`, so that it is not found
/// again.
fn beyond(t: f64) -> f64 {
    t + 1e-9 * (1.0 + t.abs())
}

impl Csg {
    #[inline(never)]
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        let mut first = None;
        self.each_crossing(ray, t_min, t_max, &mut |hit| {
            first = Some(*hit);
            false
        });
        first
    }

    /// Walks the boundary crossings of both operands in order and offers
    /// `visit` each at which the combination's inside-ness changes, until
    /// it returns false; returns whether it never did. Whether the ray
    /// starts inside an operand is read from its first crossing: leaving
    /// (normal along the ray) means inside.
    fn each_crossing(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        visit: &mut impl FnMut(&Hit) -> bool,
    ) -> bool {
        // Only the first crossing needs the whole ray (for inside-ness);
        // a ray that misses the bounds meets no crossing at all.
        if !may_hit(&self.bounds, ray, t_min, f64::INFINITY) {
            return true;
        }
        let [a, b] = &self.operands;
        let leaving = |hit: &Option<Hit>| hit.is_some_and(|h| h.normal.dot(ray.direction) > 0.0);
        let before_limit = |hit: Option<Hit>| hit.filter(|h| h.t < t_max);
        let first_a = a.hit(ray, t_min, f64::INFINITY);
        let mut in_a = leaving(&first_a);
        let Some(a_changes) = before_limit(first_a) else {
            // `a` stays as it is up to `t_max`, so only `b`'s crossings
            // can change the combination, and its inside-ness is not
            // needed.
            return !self.turns_with_b(in_a) || self.each_crossing_of_b(ray, t_min, t_max, visit);
        };
        let mut next_a = Some(a_changes);
        // While `a` stays as it is and `b` cannot change the combination,
        // `b`'s crossings are passed over: it is asked from just before
        // `a`'s first crossing, where its inside-ness starts to matter.
        let b_from = if self.turns_with_b(in_a) {
            t_min
        } else {
            before(a_changes.t).max(t_min)
        };
        let first_b = b.hit(ray, b_from, f64::INFINITY);
        let mut in_b = leaving(&first_b);
        let mut next_b = before_limit(first_b);
        for _ in 0..MAX_CSG_STEPS {
            let (hit, from_a) = match (next_a, next_b) {
                (Some(ha), Some(hb)) if ha.t <= hb.t => (ha, true),
                (Some(_), Some(hb)) => (hb, false),
                // One operand no longer crosses before `t_max`: the
                // combination changes at each of the other's crossings,
                // or never.
                (Some(ha), None) => {
                    return !self.turns_with_a(in_b)
                        || (visit(&ha) && each_crossing_of(a, ray, beyond(ha.t), t_max, visit))
                }
                (None, Some(hb)) => {
                    return !self.turns_with_b(in_a)
                        || (visit(&self.crossing_of_b(hb))
                            && self.each_crossing_of_b(ray, beyond(hb.t), t_max, visit))
                }
                (None, None) => return true,
            };
            let was_inside = self.op.combine(in_a, in_b);
            if from_a {
                in_a = !in_a;
            } else {
                in_b = !in_b;
            }
            if self.op.combine(in_a, in_b) != was_inside
                && !visit(&if from_a { hit } else { self.crossing_of_b(hit) })
            {
                return false;
            }
            // Crossings past `t_max` change nothing reported, so the
            // operands are asked only up to it from here on.
            if from_a {
                next_a = a.hit(ray, beyond(hit.t), t_max);
            } else {
                next_b = b.hit(ray, beyond(hit.t), t_max);
            }
        }
        true
    }

    /// Offers `visit` the crossings of `b` from `from` as crossings of the
    /// combination.
    fn each_crossing_of_b(
        &self,
        ray: &Ray,
        from: f64,
        t_max: f64,
        visit: &mut impl FnMut(&Hit) -> bool,
    ) -> bool {
        each_crossing_of(&self.operands[1], ray, from, t_max, &mut |hit| {
            visit(&self.crossing_of_b(*hit))
        })
    }

    /// Whether crossing `a` changes the combination while `b`'s
    /// inside-ness is `in_b`.
    fn turns_with_a(&self, in_b: bool) -> bool {
        self.op.combine(false, in_b) != self.op.combine(true, in_b)
    }

    fn turns_with_b(&self, in_a: bool) -> bool {
        self.op.combine(in_a, false) != self.op.combine(in_a, true)
    }

    /// A crossing of `b` as a hit on the combination: the subtracted
    /// operand's inside is the result's outside.
    fn crossing_of_b(&self, mut hit: Hit) -> Hit {
        if self.op == CsgOp::Difference {
            hit.normal = -hit.normal;
        }
        hit
    }
}

/// A surface and the textures that change it at each point.
#[derive(Clone, Debug)]
pub struct Material {
    pub surface: SurfaceAttributes,
    /// Innermost (the primitive's own) first.
    pub textures: Box<[TextureUse]>,
}

/// What the tracer intersects.
#[derive(Debug)]
pub struct World {
    pub bvh: Bvh,
    /// Planes and whatever else has no bounds.
    pub unbounded: Vec<Object>,
    pub materials: Vec<Material>,
}

impl World {
    pub fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        let mut nearest: Option<Hit> = None;
        for object in &self.unbounded {
            let limit = nearest.map_or(t_max, |h| h.t);
            if let Some(hit) = object.hit(ray, t_min, limit) {
                nearest = Some(hit);
            }
        }
        let limit = nearest.map_or(t_max, |h| h.t);
        let mut hit = self.bvh.hit(ray, t_min, limit).or(nearest)?;
        hit.normal = hit.normal.try_normalize().unwrap_or(DVec3::Z);
        Some(hit)
    }

    /// Offers `visit` every crossing between `t_min` and `t_max` along
    /// `ray`, object by object (each object's in order, the objects in no
    /// particular order), until it returns false; returns whether it never
    /// did. A shadow ray needs no nearest hit: what it meets only dims it.
    pub fn each_crossing(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(&Hit) -> bool,
    ) -> bool {
        let mut crossings_of = |object: &Object| {
            if let Object::Csg(csg) = object {
                // One walk, rather than one from each crossing to the next.
                return csg.each_crossing(ray, t_min, t_max, &mut visit);
            }
            let mut from = t_min;
            while let Some(hit) = object.hit(ray, from, t_max) {
                if !visit(&hit) {
                    return false;
                }
                // As far on as a ray spawned at the hit starts, so that
                // the surface is not met again.
                from = hit.t + EPSILON;
            }
            true
        };
        self.unbounded.iter().all(&mut crossings_of)
            && self.bvh.all_objects(ray, t_min, t_max, crossings_of)
    }

    /// Lowers `scene`; the diagnostics name what is not drawn.
    pub fn build(scene: &Scene, resources: &crate::Resources) -> (World, Vec<Diagnostic>) {
        let animation = &scene.animation;
        let shutter = animation.shutter.value;
        // The shutter opens at the frame's start and stays open `shutter`
        // units of time; each slice is the middle of its share.
        let moments = if shutter > 0.0 && shutter.is_finite() {
            (0..MOTION_SLICES)
                .map(|k| {
                    let time = animation.time + shutter * (k as f64 + 0.5) / MOTION_SLICES as f64;
                    scene.environment(animation.frame, time)
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut lowering = Lowering {
            scene,
            moments,
            resources,
            materials: Vec::new(),
            diagnostics: Vec::new(),
        };
        let mut objects = Vec::new();
        lowering.walk(scene.world, &mut objects);
        let (bounded, unbounded): (Vec<_>, Vec<_>) = objects
            .into_iter()
            .map(|object| (object.bounds().filter(Aabb::is_finite), object))
            .partition(|(bounds, _)| bounds.is_some());
        let bounded = bounded
            .into_iter()
            .map(|(bounds, object)| (bounds.expect("partitioned").padded(1e-7), object))
            .collect();
        let world = World {
            bvh: Bvh::build(bounded),
            unbounded: unbounded.into_iter().map(|(_, object)| object).collect(),
            materials: lowering.materials,
        };
        (world, lowering.diagnostics)
    }
}

/// Where a node is drawn from: the transformation and surface around it
/// and the textures of the objects it is inside.
#[derive(Clone)]
struct Context {
    world_from_node: DAffine3,
    /// Where the node is at each moment of the shutter, when a
    /// transformation above it varies with time and the shutter is open.
    moving: Option<Box<[DAffine3]>>,
    surface: SurfaceId,
    /// Outermost first.
    textures: Vec<TextureUse>,
}

struct Lowering<'s> {
    scene: &'s Scene,
    /// The variables at each moment of an open shutter; empty when it
    /// opens for an instant.
    moments: Vec<raykit_scene::TimeEnv>,
    resources: &'s crate::Resources,
    materials: Vec<Material>,
    diagnostics: Vec<Diagnostic>,
}

impl Lowering<'_> {
    /// Lowers everything under `root` into `out`, aggregates other than
    /// CSG flattened.
    fn walk(&mut self, root: NodeId, out: &mut Vec<Object>) {
        let mut stack = vec![(
            root,
            Context {
                world_from_node: DAffine3::IDENTITY,
                moving: None,
                surface: SurfaceId::DEFAULT,
                textures: Vec::new(),
            },
        )];
        while let Some((id, outer)) = stack.pop() {
            let node = self.scene.node(id);
            let context = self.enter(id, &outer);
            match &node.kind {
                NodeKind::Aggregate(aggregate) if aggregate.kind.is_csg() => {
                    out.extend(self.csg(id, &outer, 0));
                }
                NodeKind::Aggregate(aggregate) => stack.extend(
                    aggregate
                        .children
                        .iter()
                        .rev()
                        .map(|child| (*child, context.clone())),
                ),
                NodeKind::Instance(object) => {
                    stack.extend(self.scene.object(*object).root.map(|root| (root, context)))
                }
                NodeKind::Primitive(_) => out.extend(self.leaf(id, &context)),
            }
        }
    }

    /// The context inside node `id`.
    fn enter(&mut self, id: NodeId, outer: &Context) -> Context {
        let node = self.scene.node(id);
        let world_from_node = match node.transform() {
            Some(transform) => outer.world_from_node * transform.matrix,
            None => outer.world_from_node,
        };
        let moving = match (node.transform(), &outer.moving) {
            (Some(transform), outer_moving) if transform.varies() && !self.moments.is_empty() => {
                let mut stack = Vec::new();
                Some(
                    self.moments
                        .iter()
                        .enumerate()
                        .map(|(k, env)| {
                            let outer = outer_moving
                                .as_ref()
                                .map_or(outer.world_from_node, |m| m[k]);
                            outer * transform.matrix_at(&self.scene.exprs, env, &mut stack)
                        })
                        .collect(),
                )
            }
            (Some(transform), Some(outer_moving)) => {
                Some(outer_moving.iter().map(|m| *m * transform.matrix).collect())
            }
            (_, outer_moving) => outer_moving.clone(),
        };
        // rayshade applies an object's own textures in written order, then
        // those of the objects around it, innermost first.
        let mut textures = Vec::with_capacity(node.textures().len() + outer.textures.len());
        for texture in node.textures() {
            match prepare_texture(texture, self.scene, self.resources, world_from_node) {
                Ok(prepared) => textures.push(prepared),
                Err(diagnostic) => self.diagnostics.push(*diagnostic),
            }
        }
        textures.extend(outer.textures.iter().cloned());
        Context {
            world_from_node,
            moving,
            surface: node.surface.unwrap_or(outer.surface),
            textures,
        }
    }

    fn leaf(&mut self, id: NodeId, context: &Context) -> Option<Object> {
        let node = self.scene.node(id);
        let NodeKind::Primitive(primitive) = &node.kind else {
            return None;
        };
        let shape = match (Shape::from_primitive(primitive), primitive) {
            (Ok(shape), _) => shape,
            (Err(_), raykit_scene::Primitive::Heightfield { file }) => {
                match self.resources.heightfield(file, node.span) {
                    Ok(field) => Shape::Heightfield(field),
                    Err(diagnostic) => {
                        self.diagnostics.push(*diagnostic);
                        return None;
                    }
                }
            }
            (Err(_), _) => return None,
        };
        let matrix = context.world_from_node;
        let placement = (matrix != DAffine3::IDENTITY).then(|| Box::new(Placement::of(&matrix)));
        if placement
            .as_ref()
            .is_some_and(|p| !p.object_from_world.is_finite())
        {
            // A singular transformation (a zero scale) squashes the object
            // to nothing.
            return None;
        }
        let textures: Box<[TextureUse]> = context
            .textures
            .iter()
            .map(|texture| texture.on_primitive(&matrix))
            .collect();
        let with_uv = textures.iter().any(TextureUse::maps_by_uv);
        let (shape, placement) = match (placement, &context.moving) {
            (Some(placement), None) if !with_uv => match shape.placed(&matrix) {
                Some(placed) => (placed, None),
                None => (shape, Some(placement)),
            },
            (placement, _) => (shape, placement),
        };
        self.materials.push(Material {
            surface: self.scene.surface(context.surface).attributes,
            textures,
        });
        let motion: Option<Box<[Placement]>> = context
            .moving
            .as_ref()
            .map(|moments| moments.iter().map(Placement::of).collect());
        if motion
            .as_ref()
            .is_some_and(|m| m.iter().any(|p| !p.object_from_world.is_finite()))
        {
            return None;
        }
        let bounds = shape
            .bounds()
            .map(|local| match (&context.moving, &placement) {
                (Some(moments), _) => moments
                    .iter()
                    .fold(Aabb::EMPTY, |all, m| all.union(local.transformed(m))),
                (None, Some(_)) => local.transformed(&matrix),
                (None, None) => local,
            });
        Some(Object::Leaf(Leaf {
            shape,
            motion,
            bounds: bounds.map(|b| b.padded(1e-7)),
            placement,
            material: self.materials.len() as u32 - 1,
            with_uv,
        }))
    }

    /// A CSG node, its operands built recursively.
    fn csg(&mut self, id: NodeId, outer: &Context, nesting: usize) -> Option<Object> {
        let node = self.scene.node(id);
        let NodeKind::Aggregate(aggregate) = &node.kind else {
            return None;
        };
        // The scene model has already warned about a wrong operand count;
        // rayshade drops such an object, and so does raykit.
        let [a, b] = aggregate.children[..] else {
            return None;
        };
        let op = match aggregate.kind {
            AggregateKind::Union => CsgOp::Union,
            AggregateKind::Intersect => CsgOp::Intersect,
            _ => CsgOp::Difference,
        };
        let context = self.enter(id, outer);
        let a = self.operand(a, &context, nesting);
        let b = self.operand(b, &context, nesting);
        match (a, b) {
            (Some(a), Some(b)) => Some(Object::Csg(Box::new(Csg::new(op, [a, b])))),
            // An operand that draws nothing leaves the union as the other,
            // a difference as its first operand.
            (Some(a), None) if op != CsgOp::Intersect => Some(a),
            (None, Some(b)) if op == CsgOp::Union => Some(b),
            _ => None,
        }
    }

    /// An operand of a CSG object, `nesting` objects deep inside the
    /// outermost CSG; lists and instances in it nest as CSG objects do,
    /// since they are traced recursively too.
    fn operand(&mut self, id: NodeId, outer: &Context, nesting: usize) -> Option<Object> {
        let node = self.scene.node(id);
        if nesting >= MAX_CSG_NESTING {
            self.diagnostics.push(
                Diagnostic::error(
                    "csg-too-deep",
                    node.span,
                    format!("objects are nested more than {MAX_CSG_NESTING} deep inside CSG here"),
                )
                .with_note(
                    "raykit's renderer draws CSG operands recursively and leaves this object out",
                ),
            );
            return None;
        }
        match &node.kind {
            NodeKind::Aggregate(aggregate) if aggregate.kind.is_csg() => {
                self.csg(id, outer, nesting + 1)
            }
            NodeKind::Primitive(_) => {
                let context = self.enter(id, outer);
                self.leaf(id, &context)
            }
            _ => {
                let mut members = Vec::new();
                // Lists and instances inside an operand are flattened as at
                // the top level, but their CSG children nest.
                let context = self.enter(id, outer);
                match &node.kind {
                    NodeKind::Aggregate(aggregate) => {
                        for child in &aggregate.children {
                            push_member(&mut members, self.operand(*child, &context, nesting + 1));
                        }
                    }
                    NodeKind::Instance(object) => {
                        if let Some(root) = self.scene.object(*object).root {
                            push_member(&mut members, self.operand(root, &context, nesting + 1));
                        }
                    }
                    NodeKind::Primitive(_) => {}
                }
                match members.len() {
                    0 => None,
                    1 => members.pop(),
                    _ => Some(Object::Group(Members::Listed(members.into_boxed_slice()))),
                }
            }
        }
    }
}

/// Adds `member` to a list's members, a list's own members one by one:
/// the nearest hit of a list of lists is the nearest of all their members.
fn push_member(members: &mut Vec<Object>, member: Option<Object>) {
    match member {
        Some(Object::Group(Members::Listed(inner))) => members.extend(inner.into_vec()),
        Some(member) => members.push(member),
        None => {}
    }
}
