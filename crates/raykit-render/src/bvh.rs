//! A bounding volume hierarchy over the world's bounded objects, built by
//! binned surface-area heuristic and traversed with a fixed-size stack, so
//! that tracing a ray allocates nothing.

use glam::DVec3;

use crate::ray::{Aabb, Ray};
use crate::world::{Hit, Object};

/// Objects per leaf at most, unless they cannot be split. (Two, not four:
/// an object's hit costs more than a node's box.)
const LEAF_SIZE: usize = 2;
const BINS: usize = 12;
/// Deeper than any tree built here can be: [`Bvh::build`] stops splitting
/// before it.
const MAX_DEPTH: usize = 60;

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// A leaf's first object, or an inner node's second child (the first
    /// follows the node itself).
    index: u32,
    /// Objects in a leaf; 0 for an inner node.
    count: u32,
    /// The axis an inner node splits: a ray going down it visits the
    /// second child first, so the nearer hit is found early and prunes.
    axis: u8,
}

/// A tree at most this many inner nodes deep is walked with a stack of
/// this size, which is quicker to set up than the deepest tree's.
const SHALLOW: usize = 16;

#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    objects: Vec<Object>,
    /// The most inner nodes on a path from the root: the most far children
    /// a walk holds at once.
    depth: usize,
}

impl Bvh {
    pub fn build(items: Vec<(Aabb, Object)>) -> Bvh {
        if items.is_empty() {
            return Bvh::default();
        }
        let mut entries: Vec<(Aabb, DVec3, usize)> = items
            .iter()
            .enumerate()
            .map(|(i, (bounds, _))| (*bounds, bounds.center(), i))
            .collect();
        let mut nodes = Vec::with_capacity(2 * entries.len());
        let len = entries.len();
        build_node(&mut entries, 0, len, 0, &mut nodes);
        let mut slots: Vec<Option<Object>> = items.into_iter().map(|(_, o)| Some(o)).collect();
        let objects = entries
            .iter()
            .map(|(_, _, i)| slots[*i].take().expect("each object once"))
            .collect();
        let depth = inner_depth(&nodes);
        Bvh {
            nodes,
            objects,
            depth,
        }
    }

    /// The box around every object; empty when there are none.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |root| root.bounds)
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// Offers `visit` each object in the leaves the ray crosses between
    /// `t_min` and `t_max`, until it returns false; returns whether it
    /// never did.
    pub fn all_objects(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(&Object) -> bool,
    ) -> bool {
        let mut all = true;
        self.walk(ray, t_min, t_max, |object, limit| {
            all = visit(object);
            (!all, limit)
        });
        all
    }

    pub fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        let mut nearest: Option<Hit> = None;
        self.walk(ray, t_min, t_max, |object, limit| {
            match object.hit(ray, t_min, limit) {
                Some(hit) => {
                    nearest = Some(hit);
                    (false, hit.t)
                }
                None => (false, limit),
            }
        });
        nearest
    }

    /// Visits the objects in the leaves whose boxes the ray crosses before
    /// `t_max`; `visit` gets the current limit and returns whether to stop
    /// and the new limit.
    fn walk(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        visit: impl FnMut(&Object, f64) -> (bool, f64),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        if self.depth <= SHALLOW {
            self.walk_with::<SHALLOW>(ray, t_min, t_max, visit);
        } else {
            self.walk_with::<MAX_DEPTH>(ray, t_min, t_max, visit);
        }
    }

    /// [`Bvh::walk`] with room for `DEPTH` far children, at least the
    /// tree's depth.
    fn walk_with<const DEPTH: usize>(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(&Object, f64) -> (bool, f64),
    ) {
        let inverse = ray.inverse_direction;
        // Bit i: whether the ray goes down axis i.
        let backwards = u8::from(ray.direction.x < 0.0)
            | (u8::from(ray.direction.y < 0.0) << 1)
            | (u8::from(ray.direction.z < 0.0) << 2);
        let mut limit = t_max;
        // The node being visited is held apart; the stack keeps the far
        // children still to visit, one per level at most.
        let mut current = 0u32;
        let mut stack = [0u32; DEPTH];
        let mut top = 0;
        loop {
            let node = &self.nodes[current as usize];
            if node.bounds.hit(ray.origin, inverse, t_min, limit) {
                if node.count == 0 {
                    let (near, far) = if (backwards >> node.axis) & 1 == 1 {
                        (node.index, current + 1)
                    } else {
                        (current + 1, node.index)
                    };
                    stack[top] = far;
                    top += 1;
                    current = near;
                    continue;
                }
                let start = node.index as usize;
                for object in &self.objects[start..start + node.count as usize] {
                    let (stop, new_limit) = visit(object, limit);
                    if stop {
                        return;
                    }
                    limit = new_limit;
                }
            }
            if top == 0 {
                return;
            }
            top -= 1;
            current = stack[top];
        }
    }
}

/// The most inner nodes on a path from the root of `nodes` (each inner
/// node's children come after it).
fn inner_depth(nodes: &[Node]) -> usize {
    let mut depths = vec![0; nodes.len()];
    let mut deepest = 0;
    for (i, node) in nodes.iter().enumerate() {
        if node.count == 0 {
            let depth = depths[i] + 1;
            depths[i + 1] = depth;
            depths[node.index as usize] = depth;
            deepest = deepest.max(depth);
        }
    }
    deepest
}

fn surface_area(bounds: &Aabb) -> f64 {
    let size = (bounds.max - bounds.min).max(DVec3::ZERO);
    2.0 * (size.x * size.y + size.y * size.z + size.z * size.x)
}

/// Builds the node for `entries[start..end]` and its subtree; returns its
/// index.
fn build_node(
    entries: &mut [(Aabb, DVec3, usize)],
    start: usize,
    end: usize,
    depth: usize,
    nodes: &mut Vec<Node>,
) -> u32 {
    let bounds = entries[start..end]
        .iter()
        .fold(Aabb::EMPTY, |all, e| all.union(e.0));
    let index = nodes.len() as u32;
    nodes.push(Node {
        bounds,
        index: start as u32,
        count: (end - start) as u32,
        axis: 0,
    });
    let count = end - start;
    if count <= LEAF_SIZE || depth >= MAX_DEPTH {
        return index;
    }
    let centroids = entries[start..end]
        .iter()
        .fold(Aabb::EMPTY, |all, e| all.with_point(e.1));
    let extent = centroids.max - centroids.min;
    let axis = extent.max_position();
    if extent[axis].is_nan() || extent[axis] <= 0.0 {
        // All centres coincide: no split separates them.
        return index;
    }
    let bin_of = |c: DVec3| {
        (((c[axis] - centroids.min[axis]) / extent[axis] * BINS as f64) as usize).min(BINS - 1)
    };
    let mut bins = [(Aabb::EMPTY, 0usize); BINS];
    for entry in &entries[start..end] {
        let bin = &mut bins[bin_of(entry.1)];
        bin.0 = bin.0.union(entry.0);
        bin.1 += 1;
    }
    // The cost of splitting after each bin: area times count on each side.
    let mut best = (f64::INFINITY, 0);
    for split in 1..BINS {
        let side = |range: &[(Aabb, usize)]| {
            range
                .iter()
                .fold((Aabb::EMPTY, 0), |(b, n), (bb, bn)| (b.union(*bb), n + bn))
        };
        let (left, left_count) = side(&bins[..split]);
        let (right, right_count) = side(&bins[split..]);
        if left_count == 0 || right_count == 0 {
            continue;
        }
        let cost =
            surface_area(&left) * left_count as f64 + surface_area(&right) * right_count as f64;
        if cost < best.0 {
            best = (cost, split);
        }
    }
    let mid = if best.0.is_finite() {
        let (mut i, mut j) = (start, end);
        while i < j {
            if bin_of(entries[i].1) < best.1 {
                i += 1;
            } else {
                j -= 1;
                entries.swap(i, j);
            }
        }
        i
    } else {
        start + count / 2
    };
    if mid == start || mid == end {
        return index;
    }
    build_node(entries, start, mid, depth + 1, nodes);
    let second = build_node(entries, mid, end, depth + 1, nodes);
    nodes[index as usize].index = second;
    nodes[index as usize].count = 0;
    nodes[index as usize].axis = axis as u8;
    index
}
