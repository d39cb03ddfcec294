//! The object tree: primitives, aggregates and instances of named objects.
//!
//! Nodes live in one arena ([`crate::Scene::nodes`]) and refer to their
//! children by [`NodeId`]; a node is added when it is complete, so every
//! node comes after its children and after the named objects it
//! instantiates. The world is a list of everything instantiated at the top
//! level. A named object is stored once and shared by its instances: the
//! tree is a DAG, flattened on demand by
//! [`Scene::for_each_primitive_instance`], which composes the
//! transformations along each path (innermost first: a primitive's own,
//! then its aggregate's, then the instance's, and so on outwards).
//!
//! Blocks are walked with an explicit stack, so deep nesting cannot
//! overflow the call stack; still, no path from the world may be longer
//! than [`MAX_NESTING`] nodes (instances included), so that consumers may
//! recurse over the tree.

use std::collections::BTreeMap;

use glam::{DAffine3, DVec2, DVec3};
use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, ItemKind, ObjectKind, SmolStr};
use raykit_span::Span;
use rustc_hash::FxHashMap;

use crate::build::Builder;
use crate::names::{NameKind, Target};
use crate::surfaces::SurfaceId;
use crate::textures::Texture;
use crate::transform::Transform;
use crate::Scene;

/// The longest chain of nested objects a scene may have.
pub const MAX_NESTING: u32 = 10_000;

#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct NodeId(pub u32);

/// An index into [`crate::Scene::objects`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ObjectId(pub u32);

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct BlobElement {
    pub strength: f64,
    pub radius: f64,
    pub center: DVec3,
}

/// A triangle with a normal at each vertex, for smooth (Phong) shading.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct PhongTriangle {
    pub vertices: [DVec3; 3],
    pub normals: [DVec3; 3],
}

/// A Phong triangle with texture coordinates at each vertex.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct UvTriangle {
    pub vertices: [DVec3; 3],
    pub normals: [DVec3; 3],
    pub uvs: [DVec2; 3],
}

/// Opposite corners of a box.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct BoxCorners {
    pub low: DVec3,
    pub high: DVec3,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct PlaneShape {
    pub point: DVec3,
    pub normal: DVec3,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct DiscShape {
    pub radius: f64,
    pub center: DVec3,
    pub normal: DVec3,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct CylinderShape {
    pub radius: f64,
    pub base: DVec3,
    pub apex: DVec3,
}

/// rayshade 4.0 makes a cylinder of a cone whose radii are equal.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct ConeShape {
    pub base_radius: f64,
    pub base: DVec3,
    pub apex_radius: f64,
    pub apex: DVec3,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct TorusShape {
    pub swept_radius: f64,
    pub tube_radius: f64,
    pub center: DVec3,
    pub up: DVec3,
}

/// A primitive's geometry, as written (before any transformation). Every
/// kind larger than a sphere is boxed: a large scene is mostly one kind,
/// and each node would otherwise take the room of the largest.
#[derive(Clone, PartialEq, Debug)]
pub enum Primitive {
    Sphere {
        radius: f64,
        center: DVec3,
    },
    Box(Box<BoxCorners>),
    Plane(Box<PlaneShape>),
    Disc(Box<DiscShape>),
    Cylinder(Box<CylinderShape>),
    Cone(Box<ConeShape>),
    Torus(Box<TorusShape>),
    Triangle {
        vertices: Box<[DVec3; 3]>,
    },
    PhongTriangle(Box<PhongTriangle>),
    TriangleUv(Box<UvTriangle>),
    Polygon {
        vertices: Box<[DVec3]>,
    },
    Blob {
        threshold: f64,
        elements: Box<[BlobElement]>,
    },
    Heightfield {
        file: SmolStr,
    },
}

impl Primitive {
    /// The kinds, by the names [`Primitive::kind`] gives them.
    pub const KINDS: [&'static str; 13] = [
        "sphere",
        "box",
        "plane",
        "disc",
        "cylinder",
        "cone",
        "torus",
        "triangle",
        "phong-triangle",
        "triangleuv",
        "polygon",
        "blob",
        "heightfield",
    ];

    fn kind_index(&self) -> usize {
        match self {
            Primitive::Sphere { .. } => 0,
            Primitive::Box(_) => 1,
            Primitive::Plane(_) => 2,
            Primitive::Disc(_) => 3,
            Primitive::Cylinder(_) => 4,
            Primitive::Cone(_) => 5,
            Primitive::Torus(_) => 6,
            Primitive::Triangle { .. } => 7,
            Primitive::PhongTriangle(_) => 8,
            Primitive::TriangleUv(_) => 9,
            Primitive::Polygon { .. } => 10,
            Primitive::Blob { .. } => 11,
            Primitive::Heightfield { .. } => 12,
        }
    }

    /// The keyword, except that a triangle with normals is
    /// `phong-triangle` (both are written `triangle`).
    pub fn kind(&self) -> &'static str {
        Primitive::KINDS[self.kind_index()]
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum AggregateKind {
    List,
    Grid { voxels: [i32; 3] },
    Union,
    Intersect,
    Difference,
}

impl AggregateKind {
    pub fn keyword(self) -> &'static str {
        match self {
            AggregateKind::List => "list",
            AggregateKind::Grid { .. } => "grid",
            AggregateKind::Union => "union",
            AggregateKind::Intersect => "intersect",
            AggregateKind::Difference => "difference",
        }
    }

    pub fn is_csg(self) -> bool {
        matches!(
            self,
            AggregateKind::Union | AggregateKind::Intersect | AggregateKind::Difference
        )
    }
}

#[derive(Clone, PartialEq, Debug)]
pub struct Aggregate {
    pub kind: AggregateKind,
    /// Boxed, not a vector: a node has the room of its largest kind.
    pub children: Box<[NodeId]>,
}

#[derive(Clone, PartialEq, Debug)]
pub enum NodeKind {
    Primitive(Primitive),
    Aggregate(Aggregate),
    /// `object NAME`: the named object, drawn here.
    Instance(ObjectId),
}

#[derive(Clone, PartialEq, Debug)]
pub struct Node {
    pub kind: NodeKind,
    /// The surface bound here: the one written on the object, else its
    /// block's `applysurf` surface (see [`crate::surfaces`] for which one
    /// a primitive is finally drawn with).
    pub surface: Option<SurfaceId>,
    /// What is written after the object. Most objects have nothing, and a
    /// scene is mostly nodes: in a box of their own, the two make a node
    /// 72 bytes instead of 88.
    pub decorations: Option<Box<Decorations>>,
    /// The number of nodes on the longest path down from here.
    pub depth: u32,
    /// The object, from its keyword to its last argument or `end`.
    pub span: Span,
}

/// The transformations and textures written after an object; one or the
/// other may be missing, not both.
#[derive(Clone, PartialEq, Debug)]
pub struct Decorations {
    pub transform: Option<Transform>,
    pub textures: Box<[Texture]>,
}

impl Node {
    pub fn transform(&self) -> Option<&Transform> {
        self.decorations.as_ref()?.transform.as_ref()
    }

    pub fn textures(&self) -> &[Texture] {
        self.decorations
            .as_ref()
            .map_or(&[], |decorations| &decorations.textures)
    }
}

/// `name NAME Instance`.
#[derive(Clone, PartialEq, Debug)]
pub struct NamedObject {
    pub name: SmolStr,
    pub name_span: Span,
    pub span: Span,
    /// `None` when the object could not be read (its name still resolves).
    pub root: Option<NodeId>,
}

/// One primitive as drawn: a path from the world to it.
#[derive(Clone, Copy, Debug)]
pub struct PrimitiveInstance<'s, 'p> {
    pub node: NodeId,
    pub primitive: &'s Primitive,
    /// From the primitive's own space to the world's, at the build's frame.
    pub world_from_object: DAffine3,
    /// The surface it is drawn with.
    pub surface: SurfaceId,
    /// Whether a transformation on the path varies with time.
    pub animated: bool,
    /// The nodes from the world down to the primitive; an instance node is
    /// followed by the root of its named object.
    pub path: &'p [NodeId],
}

/// Counts of primitives by [`Primitive::kind`].
type KindCounts = [usize; Primitive::KINDS.len()];

fn add_counts(into: &mut KindCounts, from: &KindCounts) {
    for (total, n) in into.iter_mut().zip(from) {
        *total = total.saturating_add(*n);
    }
}

fn counts_map(counts: &KindCounts) -> BTreeMap<&'static str, usize> {
    Primitive::KINDS
        .iter()
        .zip(counts)
        .filter(|(_, n)| **n > 0)
        .map(|(kind, n)| (*kind, *n))
        .collect()
}

impl Scene {
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.0 as usize]
    }

    pub fn object(&self, id: ObjectId) -> &NamedObject {
        &self.objects[id.0 as usize]
    }

    /// Primitives as drawn, by kind: a named object counts once per
    /// instance, and named objects never instantiated do not count.
    pub fn primitive_counts(&self) -> BTreeMap<&'static str, usize> {
        // Children come before their parents in the arena, so one pass
        // computes every subtree's counts.
        let mut subtree: FxHashMap<u32, KindCounts> = FxHashMap::default();
        for (i, node) in self.nodes.iter().enumerate() {
            let mut counts = [0; Primitive::KINDS.len()];
            match &node.kind {
                NodeKind::Primitive(_) => continue,
                NodeKind::Aggregate(aggregate) => {
                    for child in &aggregate.children {
                        match &self.node(*child).kind {
                            NodeKind::Primitive(p) => counts[p.kind_index()] += 1,
                            _ => add_counts(&mut counts, &subtree[&child.0]),
                        }
                    }
                }
                NodeKind::Instance(object) => {
                    if let Some(root) = self.object(*object).root {
                        match &self.node(root).kind {
                            NodeKind::Primitive(p) => counts[p.kind_index()] += 1,
                            _ => add_counts(&mut counts, &subtree[&root.0]),
                        }
                    }
                }
            }
            subtree.insert(i as u32, counts);
        }
        counts_map(&subtree[&self.world.0])
    }

    /// Primitives as written, by kind: each once, wherever it is.
    pub fn written_primitive_counts(&self) -> BTreeMap<&'static str, usize> {
        let mut counts = [0; Primitive::KINDS.len()];
        for node in &self.nodes {
            if let NodeKind::Primitive(p) = &node.kind {
                counts[p.kind_index()] += 1;
            }
        }
        counts_map(&counts)
    }

    /// Visits every primitive as drawn, with its composed transformation
    /// and the surface it is drawn with.
    pub fn for_each_primitive_instance(&self, mut visit: impl FnMut(&PrimitiveInstance<'_, '_>)) {
        enum Step {
            Enter {
                node: NodeId,
                outer: DAffine3,
                surface: SurfaceId,
                animated: bool,
            },
            Leave,
        }
        let mut path = Vec::new();
        let mut steps = vec![Step::Enter {
            node: self.world,
            outer: DAffine3::IDENTITY,
            surface: SurfaceId::DEFAULT,
            animated: false,
        }];
        while let Some(step) = steps.pop() {
            let Step::Enter {
                node: id,
                outer,
                surface,
                animated,
            } = step
            else {
                path.pop();
                continue;
            };
            let node = self.node(id);
            let (matrix, animated) = match node.transform() {
                Some(transform) => (outer * transform.matrix, animated || transform.varies()),
                None => (outer, animated),
            };
            let surface = node.surface.unwrap_or(surface);
            path.push(id);
            steps.push(Step::Leave);
            let enter = |child: NodeId| Step::Enter {
                node: child,
                outer: matrix,
                surface,
                animated,
            };
            match &node.kind {
                NodeKind::Primitive(primitive) => visit(&PrimitiveInstance {
                    node: id,
                    primitive,
                    world_from_object: matrix,
                    surface,
                    animated,
                    path: &path,
                }),
                NodeKind::Aggregate(aggregate) => {
                    steps.extend(aggregate.children.iter().rev().copied().map(enter))
                }
                NodeKind::Instance(object) => steps.extend(self.object(*object).root.map(enter)),
            }
        }
    }
}

/// A block of items being read: the world, or an aggregate.
pub(crate) struct Block {
    /// The `applysurf` surface, for the objects that follow in this block.
    applied: Option<SurfaceId>,
    /// Where this block's children start in [`Builder::children`].
    first_child: usize,
    /// The aggregate whose `end` closes this block; `None` for the world.
    opened_by: Option<Opening>,
}

impl Block {
    pub(crate) fn world() -> Self {
        Block {
            applied: None,
            first_child: 0,
            opened_by: None,
        }
    }
}

struct Opening {
    kind: AggregateKind,
    keyword: Span,
    start: Span,
    /// Set when the aggregate is the body of `name NAME ...`.
    naming: Option<Box<ast::Name>>,
}

/// What an instance says besides its object; for an aggregate it is known
/// only at its `end`.
#[derive(Clone, Copy)]
struct InstanceEnd<'a> {
    /// The object's keyword.
    keyword: Span,
    /// The object, from its keyword to its last argument or `end`.
    object: Span,
    transforms: &'a [ast::Transform],
    textures: &'a [ast::Texture],
}

impl<'a> InstanceEnd<'a> {
    fn of(instance: &'a ast::Instance) -> Self {
        InstanceEnd {
            keyword: instance.object.keyword,
            object: instance.object.span,
            transforms: &instance.transforms,
            textures: &instance.textures,
        }
    }
}

/// How many nodes `items` can make at most: one per object at any depth,
/// and the world.
pub(crate) fn node_count(items: &[ast::Item]) -> usize {
    let mut count = 1;
    let mut pending = vec![items];
    while let Some(items) = pending.pop() {
        for item in items {
            let instance = match &item.kind {
                ItemKind::Instance(instance) => &**instance,
                ItemKind::NameDef(definition) => &definition.instance,
                _ => continue,
            };
            count += 1;
            if let ObjectKind::Aggregate(aggregate) = &instance.object.kind {
                pending.push(&aggregate.items);
            }
        }
    }
    count
}

#[derive(Clone, Copy)]
struct Naming<'a> {
    name: &'a ast::Name,
    item: Span,
}

/// The aggregate an item writes, with its instance and name.
pub(crate) fn aggregate_of(
    item: &ast::Item,
) -> Option<(&ast::Instance, &ast::Aggregate, Option<&ast::Name>)> {
    let (instance, name) = match &item.kind {
        ItemKind::Instance(instance) => (&**instance, None),
        ItemKind::NameDef(definition) => (&definition.instance, Some(&definition.name)),
        _ => return None,
    };
    match &instance.object.kind {
        ObjectKind::Aggregate(aggregate) => Some((instance, aggregate, name)),
        _ => None,
    }
}

impl Builder {
    /// Reads an item of the innermost open block (never an aggregate:
    /// those come as [`Builder::open`] and [`Builder::close`]).
    pub(crate) fn read_item(&mut self, item: &ast::Item) {
        if let ItemKind::Instance(instance) = &item.kind {
            return self.read_instance(instance, item.keyword, item.span);
        }
        if !self.reads_item(item.keyword, item.span) {
            return;
        }
        let applied = self.innermost().applied;
        match &item.kind {
            ItemKind::NameDef(definition) => {
                let naming = Naming {
                    name: &definition.name,
                    item: item.span,
                };
                let end = InstanceEnd::of(&definition.instance);
                self.instance(&definition.instance, Some(naming), end)
            }
            ItemKind::SurfaceDef(definition) => {
                self.surface_definition(definition, item.span, applied)
            }
            ItemKind::ApplySurf(surface) => {
                let surface = self.surface(surface, applied);
                self.innermost().applied = surface;
            }
            _ => self.item(item),
        }
    }

    /// An item that is an object, neither an aggregate nor named: `keyword`
    /// and `span` are the item's.
    pub(crate) fn read_instance(&mut self, instance: &ast::Instance, keyword: Span, span: Span) {
        if self.reads_item(keyword, span) {
            self.instance(instance, None, InstanceEnd::of(instance));
        }
    }

    /// Whether the item at `keyword` is read at all (it is not, inside an
    /// aggregate left out); notes where the top level's items are.
    fn reads_item(&mut self, keyword: Span, span: Span) -> bool {
        if self.left_out > 0 {
            return false;
        }
        if self.blocks.len() == 1 {
            self.top_level_item(keyword, span);
        }
        true
    }

    /// An aggregate begins: its items follow, up to [`Builder::close`].
    /// `start` is its item's first keyword (`name`, if it is named).
    pub(crate) fn open(
        &mut self,
        kind: &ast::AggregateKind,
        keyword: Span,
        start: Span,
        naming: Option<&ast::Name>,
    ) {
        if self.left_out > 0 || self.blocks.len() as u32 >= self.max_nesting {
            if self.left_out == 0 {
                self.too_deep(keyword);
            }
            self.left_out += 1;
            return;
        }
        let kind = self.aggregate_kind(kind);
        self.blocks.push(Block {
            applied: None,
            first_child: self.children.len(),
            opened_by: Some(Opening {
                kind,
                keyword,
                start,
                naming: naming.map(|name| Box::new(name.clone())),
            }),
        });
    }

    /// The innermost open aggregate ends: `object` runs from its keyword
    /// to its `end`, `item` from its first keyword to its last texture.
    pub(crate) fn close(
        &mut self,
        object: Span,
        item: Span,
        transforms: &[ast::Transform],
        textures: &[ast::Texture],
    ) {
        if self.left_out > 0 {
            self.left_out -= 1;
            return;
        }
        let Some(Block {
            first_child,
            opened_by: Some(opening),
            ..
        }) = self.blocks.pop_if(|block| block.opened_by.is_some())
        else {
            return;
        };
        let children = self.children.split_off(first_child);
        if self.blocks.len() == 1 {
            self.top_level_item(opening.start, item);
        }
        let end = InstanceEnd {
            keyword: opening.keyword,
            object,
            transforms,
            textures,
        };
        self.close_aggregate(opening, children, end, item);
    }

    fn innermost(&mut self) -> &mut Block {
        self.blocks
            .last_mut()
            .expect("the world block is never closed")
    }

    /// Every aggregate is closed: the world is complete.
    pub(crate) fn world(&mut self) -> NodeId {
        let children = std::mem::take(&mut self.children);
        let span = match self.top_level {
            Some((first, last)) => first.join(last),
            None => Span::default(),
        };
        self.add_world(children, span)
    }

    fn top_level_item(&mut self, keyword: Span, span: Span) {
        let first = self.top_level.map_or(span, |(first, _)| first);
        self.top_level = Some((first, span));
        if !self
            .scene
            .first_items
            .iter()
            .any(|at| at.file == keyword.file)
        {
            self.scene.first_items.push(keyword);
        }
    }

    fn add_world(&mut self, children: Vec<NodeId>, span: Span) -> NodeId {
        let depth = self.depth_below(&children) + 1;
        self.add_node(Node {
            kind: NodeKind::Aggregate(Aggregate {
                kind: AggregateKind::List,
                children: children.into_boxed_slice(),
            }),
            surface: None,
            decorations: None,
            depth,
            span,
        })
    }

    fn add_node(&mut self, node: Node) -> NodeId {
        self.scene.nodes.push(node);
        NodeId(self.scene.nodes.len() as u32 - 1)
    }

    fn depth_below(&self, children: &[NodeId]) -> u32 {
        children
            .iter()
            .map(|child| self.scene.node(*child).depth)
            .max()
            .unwrap_or(0)
    }

    /// An instance in a block, complete at once: any object but an
    /// aggregate.
    fn instance(
        &mut self,
        instance: &ast::Instance,
        naming: Option<Naming<'_>>,
        end: InstanceEnd<'_>,
    ) {
        let applied = self.innermost().applied;
        let object = &instance.object;
        let (kind, depth_below) = match &object.kind {
            // Aggregates arrive as `open` and `close`.
            ObjectKind::Aggregate(_) => return,
            ObjectKind::Primitive { surface, primitive } => {
                let surface = match surface {
                    Some(surface) => self.surface(surface, applied),
                    None => applied,
                };
                (
                    Some((NodeKind::Primitive(self.primitive(primitive)), surface)),
                    0,
                )
            }
            ObjectKind::Reference { surface, name } => {
                let surface = match surface {
                    Some(surface) => self.surface(surface, applied),
                    None => applied,
                };
                match self.scope.lookup(NameKind::Object, name) {
                    Some(Target::Object(id)) => {
                        let root = self.scene.object(id).root;
                        let depth = root.map_or(0, |root| self.scene.node(root).depth);
                        (Some((NodeKind::Instance(id), surface)), depth)
                    }
                    _ => (None, 0),
                }
            }
            ObjectKind::Invalid { surface } => {
                if let Some(surface) = surface {
                    self.surface(surface, applied);
                }
                (None, 0)
            }
        };
        let node = self.finish_instance(kind, end, applied, depth_below);
        self.place(node, naming, object.span);
    }

    /// `item` is the aggregate's whole item, its name included.
    fn close_aggregate(
        &mut self,
        opening: Opening,
        children: Vec<NodeId>,
        end: InstanceEnd<'_>,
        item: Span,
    ) {
        let keyword = opening.kind.keyword();
        if children.is_empty() {
            self.warn(
                "empty-aggregate",
                opening.keyword,
                format!("this `{keyword}` contains no objects"),
                "rayshade 4.0 warns \"Null object defined\" and drops it",
            );
        } else if opening.kind.is_csg() && children.len() != 2 {
            self.warn(
                "csg-operand-count",
                opening.keyword,
                format!(
                    "`{keyword}` combines exactly two objects; this one has {}",
                    children.len()
                ),
                "rayshade 4.0 warns and drops the whole CSG object",
            );
        }
        let depth_below = self.depth_below(&children);
        let kind = NodeKind::Aggregate(Aggregate {
            kind: opening.kind,
            children: children.into_boxed_slice(),
        });
        // The aggregate's own surface is its enclosing block's `applysurf`.
        let applied = self.innermost().applied;
        let node = self.finish_instance(Some((kind, applied)), end, applied, depth_below);
        let naming = opening.naming.as_deref().map(|name| Naming { name, item });
        self.place(node, naming, end.object);
    }

    /// Adds the transformations and textures written after the object.
    /// They are read even when the object is not kept, for their names.
    fn finish_instance(
        &mut self,
        node: Option<(NodeKind, Option<SurfaceId>)>,
        end: InstanceEnd<'_>,
        applied: Option<SurfaceId>,
        depth_below: u32,
    ) -> Option<NodeId> {
        let transform = self.transform(end.transforms);
        let textures: Box<[Texture]> = end
            .textures
            .iter()
            .filter_map(|texture| self.texture(texture, applied))
            .collect();
        let (kind, surface) = node?;
        let depth = depth_below + 1;
        // The world adds one more level above every object.
        if depth >= self.max_nesting {
            self.too_deep(end.keyword);
            return None;
        }
        let decorations = (transform.is_some() || !textures.is_empty()).then(|| {
            Box::new(Decorations {
                transform,
                textures,
            })
        });
        let decorated = decorations.is_some();
        let id = self.add_node(Node {
            kind,
            surface,
            decorations,
            depth,
            span: end.object,
        });
        if decorated {
            self.decorated.push(id);
        }
        Some(id)
    }

    /// Puts a finished object where it belongs: in its block, or under
    /// its name.
    fn place(&mut self, node: Option<NodeId>, naming: Option<Naming<'_>>, span: Span) {
        let Some(naming) = naming else {
            self.children.extend(node);
            return;
        };
        let id = ObjectId(self.scene.objects.len() as u32);
        self.scene.objects.push(NamedObject {
            name: naming.name.text.clone(),
            name_span: naming.name.span,
            span: naming.item.join(span),
            root: node,
        });
        if let Some(previous) = self
            .scope
            .define(naming.name, naming.item, Target::Object(id))
        {
            let previous = self.scope.index.definition(previous).span;
            self.diagnostics.push(
                Diagnostic::warning(
                    "duplicate-definition",
                    naming.name.span,
                    format!("object `{}` is defined again", naming.name.text),
                )
                .with_label("defined again here")
                .with_related(previous, "first defined here")
                .with_note("rayshade 4.0 silently uses this definition from here on; instances above keep the first one"),
            );
        }
    }

    fn too_deep(&mut self, keyword: Span) {
        self.diagnostics.push(
            Diagnostic::error(
                "nesting-too-deep",
                keyword,
                format!(
                    "objects are nested more than the nesting depth limit ({}, `limits.nesting-depth` in raykit.toml) here",
                    self.max_nesting
                ),
            )
            .with_note("raykit leaves out this object and everything in it"),
        );
    }

    fn aggregate_kind(&mut self, kind: &ast::AggregateKind) -> AggregateKind {
        match kind {
            ast::AggregateKind::List => AggregateKind::List,
            ast::AggregateKind::Grid(voxels) => AggregateKind::Grid {
                voxels: [0, 1, 2].map(|axis| self.integer(&voxels[axis], "grid")),
            },
            ast::AggregateKind::Union => AggregateKind::Union,
            ast::AggregateKind::Intersect => AggregateKind::Intersect,
            ast::AggregateKind::Difference => AggregateKind::Difference,
        }
    }

    fn primitive(&mut self, primitive: &ast::Primitive) -> Primitive {
        use ast::Primitive as P;
        match primitive {
            P::Sphere(sphere) => Primitive::Sphere {
                radius: self.number(&sphere.radius, "sphere"),
                center: self.vector(&sphere.center, "sphere"),
            },
            P::Box(corners) => Primitive::Box(Box::new(BoxCorners {
                low: self.vector(&corners.low, "box"),
                high: self.vector(&corners.high, "box"),
            })),
            P::Plane(plane) => Primitive::Plane(Box::new(PlaneShape {
                point: self.vector(&plane.point, "plane"),
                normal: self.vector(&plane.normal, "plane"),
            })),
            P::Disc(disc) => Primitive::Disc(Box::new(DiscShape {
                radius: self.number(&disc.radius, "disc"),
                center: self.vector(&disc.center, "disc"),
                normal: self.vector(&disc.normal, "disc"),
            })),
            P::Cylinder(cylinder) => Primitive::Cylinder(Box::new(CylinderShape {
                radius: self.number(&cylinder.radius, "cylinder"),
                base: self.vector(&cylinder.base, "cylinder"),
                apex: self.vector(&cylinder.apex, "cylinder"),
            })),
            P::Cone(cone) => Primitive::Cone(Box::new(ConeShape {
                base_radius: self.number(&cone.base_radius, "cone"),
                base: self.vector(&cone.base, "cone"),
                apex_radius: self.number(&cone.apex_radius, "cone"),
                apex: self.vector(&cone.apex, "cone"),
            })),
            P::Torus(torus) => Primitive::Torus(Box::new(TorusShape {
                swept_radius: self.number(&torus.swept_radius, "torus"),
                tube_radius: self.number(&torus.tube_radius, "torus"),
                center: self.vector(&torus.center, "torus"),
                up: self.vector(&torus.up, "torus"),
            })),
            P::Triangle { vertices } => Primitive::Triangle {
                vertices: Box::new(vertices.each_ref().map(|v| self.vector(v, "triangle"))),
            },
            P::PhongTriangle { vertices } => {
                let mut triangle = PhongTriangle {
                    vertices: [DVec3::ZERO; 3],
                    normals: [DVec3::ZERO; 3],
                };
                for (i, (vertex, normal)) in vertices.iter().enumerate() {
                    triangle.vertices[i] = self.vector(vertex, "triangle");
                    triangle.normals[i] = self.vector(normal, "triangle");
                }
                Primitive::PhongTriangle(Box::new(triangle))
            }
            P::TriangleUv { vertices } => {
                let mut triangle = UvTriangle {
                    vertices: [DVec3::ZERO; 3],
                    normals: [DVec3::ZERO; 3],
                    uvs: [DVec2::ZERO; 3],
                };
                for (i, vertex) in vertices.iter().enumerate() {
                    triangle.vertices[i] = self.vector(&vertex.position, "triangleuv");
                    triangle.normals[i] = self.vector(&vertex.normal, "triangleuv");
                    let [u, v] = vertex.uv.each_ref().map(|e| self.number(e, "triangleuv"));
                    triangle.uvs[i] = DVec2::new(u, v);
                }
                Primitive::TriangleUv(Box::new(triangle))
            }
            P::Polygon { vertices } => Primitive::Polygon {
                vertices: vertices.iter().map(|v| self.vector(v, "polygon")).collect(),
            },
            P::Blob(blob) => Primitive::Blob {
                threshold: self.number(&blob.threshold, "blob"),
                elements: blob
                    .elements
                    .iter()
                    .map(|element| BlobElement {
                        strength: self.number(&element.strength, "blob"),
                        radius: self.number(&element.radius, "blob"),
                        center: self.vector(&element.center, "blob"),
                    })
                    .collect(),
            },
            P::Heightfield { file } => Primitive::Heightfield {
                file: file.text.clone(),
            },
        }
    }
}
