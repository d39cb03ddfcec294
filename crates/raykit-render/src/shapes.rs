//! The primitives' geometry in their own space: where a ray meets them and
//! the outward normal there.
//!
//! Each shape is prepared once from the scene's [`Primitive`] (normals
//! normalised, frames built) so that an intersection does no set-up work.
//! A degenerate primitive (zero radius, collinear triangle, zero normal)
//! becomes a shape that nothing hits, as it draws nothing in rayshade.

use glam::{DAffine3, DMat3, DVec2, DVec3};
use raykit_scene::Primitive;

use crate::ray::{Aabb, Ray};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    pub t: f64,
    /// Outward (for closed shapes) and of unit length, in the shape's space.
    pub normal: DVec3,
    /// Surface coordinates for textures that map by uv.
    pub uv: DVec2,
}

/// A cone frustum or (equal radii) a cylinder, open at both ends as in
/// rayshade.
#[derive(Clone, Debug, PartialEq)]
pub struct Cone {
    base: DVec3,
    /// Unit vector from base to apex.
    axis: DVec3,
    length: f64,
    base_radius: f64,
    /// How much the radius grows per unit along the axis.
    slope: f64,
    /// Two unit vectors across the axis, for uv.
    across: [DVec3; 2],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Triangle {
    vertices: [DVec3; 3],
    edges: [DVec3; 2],
    normal: DVec3,
    /// Per-vertex normals for Phong shading.
    vertex_normals: Option<[DVec3; 3]>,
    uvs: Option<[DVec2; 3]>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Box<[DVec3]>,
    normal: DVec3,
    /// The two axes the polygon is projected onto for the inside test:
    /// those other than its normal's largest component.
    axes: [usize; 2],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Torus {
    center: DVec3,
    /// Unit axis of the ring.
    up: DVec3,
    across: [DVec3; 2],
    swept_radius: f64,
    tube_radius: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Sphere {
        center: DVec3,
        radius: f64,
    },
    Box {
        low: DVec3,
        high: DVec3,
    },
    Plane {
        point: DVec3,
        normal: DVec3,
    },
    Disc {
        center: DVec3,
        normal: DVec3,
        radius: f64,
    },
    Cone(Cone),
    Torus(Torus),
    Triangle(Box<Triangle>),
    Polygon(Polygon),
    Blob(Blob),
    Heightfield(std::sync::Arc<Heightfield>),
    /// A degenerate primitive: drawn as nothing.
    Nothing,
}

/// A primitive whose geometry is in a file, which the caller reads.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct NeedsFile;

/// Two unit vectors perpendicular to `axis` (unit) and to each other.
pub fn perpendiculars(axis: DVec3) -> [DVec3; 2] {
    let (a, b) = axis.any_orthonormal_pair();
    [a, b]
}

impl Shape {
    /// The shape of every primitive but a heightfield, whose altitudes are
    /// read by [`crate::Resources::heightfield`].
    pub fn from_primitive(primitive: &Primitive) -> Result<Shape, NeedsFile> {
        Ok(match primitive {
            Primitive::Sphere { radius, center } if radius.abs() > 0.0 => Shape::Sphere {
                center: *center,
                radius: radius.abs(),
            },
            Primitive::Box(corners) => Shape::Box {
                low: corners.low.min(corners.high),
                high: corners.low.max(corners.high),
            },
            Primitive::Plane(plane) => match plane.normal.try_normalize() {
                Some(normal) => Shape::Plane {
                    point: plane.point,
                    normal,
                },
                None => Shape::Nothing,
            },
            Primitive::Disc(disc) => match disc.normal.try_normalize() {
                Some(normal) => Shape::Disc {
                    center: disc.center,
                    normal,
                    radius: disc.radius.abs(),
                },
                None => Shape::Nothing,
            },
            Primitive::Cylinder(c) => cone(c.base, c.radius, c.apex, c.radius),
            Primitive::Cone(c) => cone(c.base, c.base_radius, c.apex, c.apex_radius),
            Primitive::Torus(torus) => match torus.up.try_normalize() {
                Some(up) if torus.tube_radius > 0.0 => Shape::Torus(Torus {
                    center: torus.center,
                    up,
                    across: perpendiculars(up),
                    swept_radius: torus.swept_radius,
                    tube_radius: torus.tube_radius,
                }),
                _ => Shape::Nothing,
            },
            Primitive::Triangle { vertices } => triangle(**vertices, None, None),
            Primitive::PhongTriangle(t) => triangle(t.vertices, Some(t.normals), None),
            Primitive::TriangleUv(t) => triangle(t.vertices, Some(t.normals), Some(t.uvs)),
            Primitive::Polygon { vertices } => polygon(vertices),
            Primitive::Blob {
                threshold,
                elements,
            } => blob(*threshold, elements),
            Primitive::Heightfield { .. } => return Err(NeedsFile),
            Primitive::Sphere { .. } => Shape::Nothing,
        })
    }

    /// The shape where `matrix` puts it, for a sphere, disc, cylinder or
    /// cone that `matrix` only moves, turns and scales evenly across its
    /// axis, so that rays need not be taken into the shape's own space;
    /// `None` for any other. (Its uv coordinates would change.)
    pub fn placed(&self, matrix: &DAffine3) -> Option<Shape> {
        let linear = matrix.matrix3;
        match self {
            Shape::Sphere { center, radius } => Some(Shape::Sphere {
                center: matrix.transform_point3(*center),
                radius: radius * even_scale(linear, [DVec3::X, DVec3::Y, DVec3::Z])?,
            }),
            Shape::Disc {
                center,
                normal,
                radius,
            } => Some(Shape::Disc {
                center: matrix.transform_point3(*center),
                normal: (linear.inverse().transpose() * *normal).try_normalize()?,
                radius: radius * even_scale(linear, perpendiculars(*normal))?,
            }),
            Shape::Cone(c) => {
                let scale = even_scale(linear, c.across)?;
                let along = linear * c.axis;
                let square = c
                    .across
                    .iter()
                    .all(|a| (linear * *a).dot(along).abs() <= EVEN * scale * along.length());
                let apex = c.base + c.axis * c.length;
                let apex_radius = c.base_radius + c.slope * c.length;
                square.then(|| {
                    cone(
                        matrix.transform_point3(c.base),
                        c.base_radius * scale,
                        matrix.transform_point3(apex),
                        apex_radius * scale,
                    )
                })
            }
            _ => None,
        }
    }

    /// The box around the shape; `None` when it is unbounded (a plane).
    pub fn bounds(&self) -> Option<Aabb> {
        Some(match self {
            Shape::Sphere { center, radius } => Aabb {
                min: *center - DVec3::splat(*radius),
                max: *center + DVec3::splat(*radius),
            },
            Shape::Box { low, high } => Aabb {
                min: *low,
                max: *high,
            },
            Shape::Plane { .. } => return None,
            Shape::Disc {
                center,
                normal,
                radius,
            } => {
                let extent = circle_extent(*normal, *radius);
                Aabb {
                    min: *center - extent,
                    max: *center + extent,
                }
            }
            Shape::Cone(c) => {
                let apex = c.base + c.axis * c.length;
                let radius = c.base_radius.max(c.base_radius + c.slope * c.length);
                Aabb::from_points([c.base, apex]).padded(radius)
            }
            Shape::Torus(t) => {
                // The tube reaches its radius beyond the ring: much
                // tighter than a cube along the axis of a flat ring.
                let extent =
                    circle_extent(t.up, t.swept_radius.abs()) + DVec3::splat(t.tube_radius);
                Aabb {
                    min: t.center - extent,
                    max: t.center + extent,
                }
            }
            Shape::Triangle(t) => Aabb::from_points(t.vertices),
            Shape::Polygon(p) => Aabb::from_points(p.vertices.iter().copied()),
            Shape::Heightfield(h) => h.bounds(),
            Shape::Blob(b) => b.elements.iter().fold(Aabb::EMPTY, |all, e| {
                all.union(Aabb::from_points([e.center]).padded(e.radius))
            }),
            Shape::Nothing => Aabb::EMPTY,
        })
    }

    /// The nearest hit with `t` in `(t_min, t_max)`. Without `with_uv`
    /// spheres, boxes, cones, cylinders and tori leave `uv` at 0 and spare
    /// working it out.
    ///
    /// Tori, blobs and heightfields are hit out of line: their stack
    /// (a blob's cache of quartics) would otherwise be set up for every
    /// shape, and the rest is small enough to inline into a leaf's hit.
    #[inline]
    pub fn hit(&self, ray: &Ray, t_min: f64, t_max: f64, with_uv: bool) -> Option<ShapeHit> {
        match self {
            Shape::Sphere { center, radius } => {
                sphere_hit(*center, *radius, ray, t_min, t_max, with_uv)
            }
            Shape::Box { low, high } => box_hit(*low, *high, ray, t_min, t_max),
            Shape::Plane { point, normal } => {
                let t = plane_t(*point, *normal, ray)?;
                (t > t_min && t < t_max).then(|| {
                    let p = ray.at(t);
                    ShapeHit {
                        t,
                        normal: *normal,
                        uv: DVec2::new(p.x, p.y),
                    }
                })
            }
            Shape::Disc {
                center,
                normal,
                radius,
            } => {
                let t = plane_t(*center, *normal, ray)?;
                let offset = ray.at(t) - *center;
                (t > t_min && t < t_max && offset.length_squared() <= radius * radius).then(|| {
                    ShapeHit {
                        t,
                        normal: *normal,
                        uv: DVec2::new(offset.length() / radius.max(f64::MIN_POSITIVE), 0.0),
                    }
                })
            }
            Shape::Cone(cone) => cone.hit(ray, t_min, t_max, with_uv),
            Shape::Torus(torus) => torus.hit(ray, t_min, t_max, with_uv),
            Shape::Triangle(triangle) => triangle.hit(ray, t_min, t_max),
            Shape::Polygon(polygon) => polygon.hit(ray, t_min, t_max),
            Shape::Blob(blob) => blob.hit(ray, t_min, t_max),
            Shape::Heightfield(field) => field.hit(ray, t_min, t_max),
            Shape::Nothing => None,
        }
    }
}

impl Shape {
    /// The direction in which u grows at `point` on the shape (its own
    /// space), where uv bump textures tilt the normal: around the axis of
    /// spheres and cones; x where rayshade gives a shape no such direction.
    pub fn u_direction(&self, point: DVec3) -> DVec3 {
        let around = |offset: DVec3, across: [DVec3; 2]| {
            let (x, y) = (offset.dot(across[0]), offset.dot(across[1]));
            (across[1] * x - across[0] * y).try_normalize()
        };
        match self {
            Shape::Sphere { center, .. } => {
                let d = point - *center;
                DVec3::new(-d.y, d.x, 0.0).try_normalize()
            }
            Shape::Cone(cone) => around(point - cone.base, cone.across),
            _ => None,
        }
        .unwrap_or(DVec3::X)
    }
}

/// How closely lengths must agree, and right angles stay right, for a
/// transformation to count as even.
const EVEN: f64 = 1e-12;

/// How much `linear` stretches each of the orthonormal `axes`, when it
/// stretches them alike and keeps them at right angles.
fn even_scale<const N: usize>(linear: DMat3, axes: [DVec3; N]) -> Option<f64> {
    let images = axes.map(|a| linear * a);
    let scale = images[0].length();
    let even = images.iter().enumerate().all(|(i, u)| {
        (u.length() - scale).abs() <= EVEN * scale
            && images[i + 1..]
                .iter()
                .all(|v| u.dot(*v).abs() <= EVEN * scale * scale)
    });
    (even && scale > 0.0 && scale.is_finite()).then_some(scale)
}

/// How far a circle of `radius` about unit `normal` reaches from its
/// centre along each axis: radius * sqrt(1 - normal_i^2).
fn circle_extent(normal: DVec3, radius: f64) -> DVec3 {
    let extent = (DVec3::ONE - normal * normal).max(DVec3::ZERO);
    DVec3::new(extent.x.sqrt(), extent.y.sqrt(), extent.z.sqrt()) * radius
}

fn plane_t(point: DVec3, normal: DVec3, ray: &Ray) -> Option<f64> {
    let denominator = normal.dot(ray.direction);
    if denominator == 0.0 {
        return None;
    }
    let t = normal.dot(point - ray.origin) / denominator;
    t.is_finite().then_some(t)
}

/// The roots of a t^2 + b t + c, smaller first.
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    let discriminant = b * b - 4.0 * a * c;
    if discriminant < 0.0 || !discriminant.is_finite() {
        return None;
    }
    // The numerically stable form: no cancellation between b and the root.
    let q = -0.5 * (b + b.signum() * discriminant.sqrt());
    let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some((r0.min(r1), r0.max(r1)))
}

fn sphere_hit(
    center: DVec3,
    radius: f64,
    ray: &Ray,
    t_min: f64,
    t_max: f64,
    with_uv: bool,
) -> Option<ShapeHit> {
    let offset = ray.origin - center;
    let a = ray.direction.length_squared();
    let b = 2.0 * offset.dot(ray.direction);
    let c = offset.length_squared() - radius * radius;
    let (t0, t1) = quadratic(a, b, c)?;
    let t = [t0, t1].into_iter().find(|t| *t > t_min && *t < t_max)?;
    let normal = (ray.at(t) - center) / radius;
    let uv = if with_uv {
        sphere_uv(normal)
    } else {
        DVec2::ZERO
    };
    Some(ShapeHit { t, normal, uv })
}

/// rayshade's uv on a sphere at unit `direction` from its centre: u the
/// turn from +x towards +y, 0 at the poles; v from 0 at the -z pole to 1
/// at the +z pole.
pub fn sphere_uv(direction: DVec3) -> DVec2 {
    let v = (-direction.z).clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
    let u = if v < EPSILON || (v - 1.0).abs() < EPSILON {
        0.0
    } else {
        turn(direction.x, direction.y)
    };
    DVec2::new(u, v)
}

/// The angle from +x to (x, y), as a fraction of a turn in [0, 1).
fn turn(x: f64, y: f64) -> f64 {
    let angle = y.atan2(x);
    let angle = if angle < 0.0 {
        angle + std::f64::consts::TAU
    } else {
        angle
    };
    (angle / std::f64::consts::TAU).min(1.0 - f64::EPSILON)
}

/// rayshade's closeness test for positions and directions.
const EPSILON: f64 = 1e-5;

/// The directions across a cylinder's or cone's `axis` that rayshade's
/// canonical frame (`CoordSysTransform`) gives its x and y: u is measured
/// from the first towards the second, so textures start where rayshade's
/// do.
pub fn rayshade_across(axis: DVec3) -> [DVec3; 2] {
    let turn_axis = if 1.0 - axis.z.abs() < EPSILON {
        DVec3::X
    } else {
        DVec3::new(axis.y, -axis.x, 0.0).normalize()
    };
    let angle = -axis.z.clamp(-1.0, 1.0).acos();
    let (sin, cos) = angle.sin_cos();
    let [n1, n2, n3] = turn_axis.to_array();
    // The first two rows of rayshade's rotation matrix (row vectors).
    let x = DVec3::new(
        n1 * n1 + (1.0 - n1 * n1) * cos,
        n1 * n2 * (1.0 - cos) + n3 * sin,
        n1 * n3 * (1.0 - cos) - n2 * sin,
    );
    let y = DVec3::new(
        n1 * n2 * (1.0 - cos) - n3 * sin,
        n2 * n2 + (1.0 - n2 * n2) * cos,
        n2 * n3 * (1.0 - cos) + n1 * sin,
    );
    [x, y]
}

/// A box has no uv of its own in rayshade: a uv texture reads (0, 0) all
/// over it.
fn box_hit(low: DVec3, high: DVec3, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
    // Each face's distance by division, as rayshade finds it: a hit point
    // from the reciprocal's product lands a last bit off the face more
    // often, which a checker's cell boundary on the face turns into dots.
    let (mut near, mut far) = (DVec3::splat(f64::NEG_INFINITY), DVec3::splat(f64::INFINITY));
    for axis in 0..3 {
        let (origin, direction) = (ray.origin[axis], ray.direction[axis]);
        if direction == 0.0 {
            if origin < low[axis] || origin > high[axis] {
                return None;
            }
            continue;
        }
        let t0 = (low[axis] - origin) / direction;
        let t1 = (high[axis] - origin) / direction;
        near[axis] = t0.min(t1);
        far[axis] = t0.max(t1);
    }
    let t_near = near.max_element();
    let t_far = far.min_element();
    if t_near > t_far {
        return None;
    }
    // Entering (from outside) or, from inside, leaving.
    let (t, faces) = if t_near > t_min && t_near < t_max {
        (t_near, near)
    } else if t_far > t_min && t_far < t_max {
        (t_far, far)
    } else {
        return None;
    };
    let axis = (0..3).find(|i| faces[*i] == t).unwrap_or({
        if faces.x >= faces.y && faces.x >= faces.z {
            0
        } else if faces.y >= faces.z {
            1
        } else {
            2
        }
    });
    let mut normal = DVec3::ZERO;
    // Outward: towards the side of the box the hit point is on.
    let p = ray.at(t);
    let mid = (low + high) * 0.5;
    normal[axis] = if p[axis] >= mid[axis] { 1.0 } else { -1.0 };
    Some(ShapeHit {
        t,
        normal,
        uv: DVec2::ZERO,
    })
}

fn cone(base: DVec3, base_radius: f64, apex: DVec3, apex_radius: f64) -> Shape {
    let axis = apex - base;
    let length = axis.length();
    match axis.try_normalize() {
        Some(axis) if length > 0.0 && (base_radius != 0.0 || apex_radius != 0.0) => {
            Shape::Cone(Cone {
                base,
                axis,
                length,
                base_radius: base_radius.abs(),
                slope: (apex_radius.abs() - base_radius.abs()) / length,
                across: rayshade_across(axis),
            })
        }
        _ => Shape::Nothing,
    }
}

impl Cone {
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64, with_uv: bool) -> Option<ShapeHit> {
        let offset = ray.origin - self.base;
        let along_origin = offset.dot(self.axis);
        let along_direction = ray.direction.dot(self.axis);
        let radial_origin = offset - self.axis * along_origin;
        let radial_direction = ray.direction - self.axis * along_direction;
        let k = self.slope;
        let radius_at_origin = self.base_radius + k * along_origin;
        let a = radial_direction.length_squared() - k * k * along_direction * along_direction;
        let b =
            2.0 * (radial_origin.dot(radial_direction) - k * along_direction * radius_at_origin);
        let c = radial_origin.length_squared() - radius_at_origin * radius_at_origin;
        let (t0, t1) = quadratic(a, b, c)?;
        [t0, t1].into_iter().find_map(|t| {
            if !(t > t_min && t < t_max) {
                return None;
            }
            let height = along_origin + t * along_direction;
            // Within the frustum, and on its own nappe (not the mirror cone
            // beyond the point where the radius would be negative).
            if height < 0.0 || height > self.length || self.base_radius + k * height < 0.0 {
                return None;
            }
            let radial = (radial_origin + radial_direction * t).try_normalize()?;
            let normal = (radial - self.axis * k).normalize();
            let uv = if with_uv {
                let u = turn(radial.dot(self.across[0]), radial.dot(self.across[1]));
                DVec2::new(u, height / self.length)
            } else {
                DVec2::ZERO
            };
            Some(ShapeHit { t, normal, uv })
        })
    }
}

fn triangle(
    vertices: [DVec3; 3],
    vertex_normals: Option<[DVec3; 3]>,
    uvs: Option<[DVec2; 3]>,
) -> Shape {
    let edges = [vertices[1] - vertices[0], vertices[2] - vertices[0]];
    let Some(normal) = edges[0].cross(edges[1]).try_normalize() else {
        return Shape::Nothing;
    };
    let vertex_normals =
        vertex_normals.map(|normals| normals.map(|n| n.try_normalize().unwrap_or(normal)));
    // rayshade orients a Phong triangle's face by its vertex normals.
    let normal = match vertex_normals {
        Some(n) if (n[0] + n[1] + n[2]).dot(normal) < 0.0 => -normal,
        _ => normal,
    };
    Shape::Triangle(Box::new(Triangle {
        vertices,
        edges,
        normal,
        vertex_normals,
        uvs,
    }))
}

impl Triangle {
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let (t, b1, b2) = moller_trumbore(self.vertices[0], self.edges, ray, t_min, t_max)?;
        let b0 = 1.0 - b1 - b2;
        let normal = match &self.vertex_normals {
            Some(n) => (n[0] * b0 + n[1] * b1 + n[2] * b2)
                .try_normalize()
                .unwrap_or(self.normal),
            None => self.normal,
        };
        let uv = match &self.uvs {
            Some(uv) => uv[0] * b0 + uv[1] * b1 + uv[2] * b2,
            None => DVec2::new(b1, b2),
        };
        Some(ShapeHit { t, normal, uv })
    }
}

/// Where a ray meets the triangle at `origin` spanned by `edges`: the
/// distance and the barycentric weights of the second and third vertices
/// (Möller–Trumbore).
fn moller_trumbore(
    origin: DVec3,
    edges: [DVec3; 2],
    ray: &Ray,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, f64, f64)> {
    let p = ray.direction.cross(edges[1]);
    let determinant = edges[0].dot(p);
    if determinant == 0.0 || !determinant.is_finite() {
        return None;
    }
    let inverse = 1.0 / determinant;
    let s = ray.origin - origin;
    let b1 = s.dot(p) * inverse;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let q = s.cross(edges[0]);
    let b2 = ray.direction.dot(q) * inverse;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = edges[1].dot(q) * inverse;
    (t > t_min && t < t_max).then_some((t, b1, b2))
}

/// Altitudes at or below this leave their triangles out (height.tex).
const HEIGHTFIELD_HOLE: f32 = -1000.0;

/// A square grid of altitudes over the unit square, drawn as two triangles
/// per cell and traversed cell by cell along the ray.
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    size: usize,
    /// Row by row from y = 0, `size` values each.
    heights: Box<[f32]>,
    low: f64,
    high: f64,
}

impl Heightfield {
    /// Reads the heightfield file format: a 32-bit size, then size^2
    /// 32-bit floats, in this machine's byte order (as rayshade writes it).
    pub fn parse(bytes: &[u8]) -> Result<Heightfield, String> {
        let size = bytes
            .get(..4)
            .map(|b| i32::from_ne_bytes(b.try_into().expect("4 bytes")))
            .ok_or("the file is shorter than its size field")?;
        if !(2..=8192).contains(&size) {
            return Err(format!(
                "a size of {size} is not one raykit reads (2 to 8192)"
            ));
        }
        let size = size as usize;
        let data = &bytes[4..];
        if data.len() < size * size * 4 {
            return Err(format!(
                "a size of {size} needs {} altitudes; the file has {}",
                size * size,
                data.len() / 4
            ));
        }
        let heights: Box<[f32]> = data[..size * size * 4]
            .chunks_exact(4)
            .map(|b| f32::from_ne_bytes(b.try_into().expect("4 bytes")))
            .map(|h| if h.is_finite() { h } else { HEIGHTFIELD_HOLE })
            .collect();
        let drawn = heights.iter().filter(|h| **h > HEIGHTFIELD_HOLE);
        let low = drawn.clone().fold(f32::INFINITY, |m, h| m.min(*h));
        let high = drawn.fold(f32::NEG_INFINITY, |m, h| m.max(*h));
        Ok(Heightfield {
            size,
            heights,
            low: f64::from(low),
            high: f64::from(high),
        })
    }

    fn vertex(&self, i: usize, j: usize) -> Option<DVec3> {
        let h = self.heights[j * self.size + i];
        let scale = 1.0 / (self.size - 1) as f64;
        (h > HEIGHTFIELD_HOLE).then(|| DVec3::new(i as f64 * scale, j as f64 * scale, f64::from(h)))
    }

    fn bounds(&self) -> Aabb {
        Aabb {
            min: DVec3::new(0.0, 0.0, self.low),
            max: DVec3::new(1.0, 1.0, self.high),
        }
    }

    fn cell_hit(&self, i: usize, j: usize, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let corners = [
            self.vertex(i, j),
            self.vertex(i + 1, j),
            self.vertex(i + 1, j + 1),
            self.vertex(i, j + 1),
        ];
        let mut nearest: Option<ShapeHit> = None;
        // Split as rayshade splits a cell: along the diagonal from
        // (i + 1, j) to (i, j + 1).
        for [a, b, c] in [[0, 1, 3], [1, 2, 3]] {
            let (Some(a), Some(b), Some(c)) = (corners[a], corners[b], corners[c]) else {
                continue;
            };
            let edges = [b - a, c - a];
            let limit = nearest.map_or(t_max, |h| h.t);
            if let Some((t, _, _)) = moller_trumbore(a, edges, ray, t_min, limit) {
                let normal = edges[0].cross(edges[1]).try_normalize()?;
                let p = ray.at(t);
                nearest = Some(ShapeHit {
                    t,
                    normal,
                    uv: DVec2::new(p.x, p.y),
                });
            }
        }
        nearest
    }

    #[inline(never)]
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let bounds = self.bounds();
        let inverse = ray.inverse_direction;
        let t0 = (bounds.min - ray.origin) * inverse;
        let t1 = (bounds.max - ray.origin) * inverse;
        let enter = t0.min(t1).max_element().max(t_min);
        let leave = t0.max(t1).min_element().min(t_max);
        // (NaN bounds compare false: no hit.)
        if enter.partial_cmp(&leave).is_none_or(|o| o.is_gt()) {
            return None;
        }
        // A 2D walk through the cells the ray crosses (Amanatides-Woo).
        let cells = (self.size - 1) as f64;
        let start = ray.at(enter);
        let cell_of = |v: f64| ((v * cells).floor().max(0.0) as usize).min(self.size - 2);
        let (mut i, mut j) = (cell_of(start.x), cell_of(start.y));
        let step = |d: f64| if d > 0.0 { 1 } else { -1 };
        let (step_i, step_j) = (step(ray.direction.x), step(ray.direction.y));
        // A ray parallel to an axis never crosses that axis's boundaries.
        let next_boundary = |cell: usize, s: i32, o: f64, inv: f64| {
            let edge = (cell as f64 + if s > 0 { 1.0 } else { 0.0 }) / cells;
            let t = (edge - o) * inv;
            if inv.is_finite() && !t.is_nan() {
                t
            } else {
                f64::INFINITY
            }
        };
        let mut next_i = next_boundary(i, step_i, ray.origin.x, inverse.x);
        let mut next_j = next_boundary(j, step_j, ray.origin.y, inverse.y);
        let delta_i = (inverse.x / cells).abs();
        let delta_j = (inverse.y / cells).abs();
        for _ in 0..2 * self.size + 2 {
            let cell_end = next_i.min(next_j).min(leave);
            if let Some(hit) = self.cell_hit(i, j, ray, t_min, t_max.min(cell_end + 1e-9)) {
                return Some(hit);
            }
            if cell_end >= leave {
                return None;
            }
            if next_i < next_j {
                i = i
                    .checked_add_signed(step_i as isize)
                    .filter(|n| *n < self.size - 1)?;
                next_i += delta_i;
            } else {
                j = j
                    .checked_add_signed(step_j as isize)
                    .filter(|n| *n < self.size - 1)?;
                next_j += delta_j;
            }
        }
        None
    }
}

fn polygon(vertices: &[DVec3]) -> Shape {
    if vertices.len() < 3 {
        return Shape::Nothing;
    }
    // Newell's method: robust for any planar polygon, convex or not.
    let mut normal = DVec3::ZERO;
    for (i, a) in vertices.iter().enumerate() {
        let b = vertices[(i + 1) % vertices.len()];
        normal += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let Some(normal) = normal.try_normalize() else {
        return Shape::Nothing;
    };
    let dominant = normal.abs().max_position();
    let axes = match dominant {
        0 => [1, 2],
        1 => [2, 0],
        _ => [0, 1],
    };
    Shape::Polygon(Polygon {
        vertices: vertices.into(),
        normal,
        axes,
    })
}

impl Polygon {
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let t = plane_t(self.vertices[0], self.normal, ray)?;
        if !(t > t_min && t < t_max) {
            return None;
        }
        let p = ray.at(t);
        let [u, v] = self.axes;
        let (pu, pv) = (p[u], p[v]);
        // Even-odd crossing test in the projection.
        let mut inside = false;
        let n = self.vertices.len();
        for i in 0..n {
            let a = self.vertices[i];
            let b = self.vertices[(i + n - 1) % n];
            if (a[v] > pv) != (b[v] > pv) {
                let crossing = a[u] + (pv - a[v]) * (b[u] - a[u]) / (b[v] - a[v]);
                if pu < crossing {
                    inside = !inside;
                }
            }
        }
        inside.then_some(ShapeHit {
            t,
            normal: self.normal,
            uv: DVec2::new(pu, pv),
        })
    }
}

impl Torus {
    #[inline(never)]
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64, with_uv: bool) -> Option<ShapeHit> {
        // In the torus's frame, with the ray's direction normalised so that
        // the quartic's coefficients stay well scaled.
        let scale = ray.direction.length();
        if scale == 0.0 || !scale.is_finite() {
            return None;
        }
        let frame =
            |v: DVec3| DVec3::new(v.dot(self.across[0]), v.dot(self.across[1]), v.dot(self.up));
        let o = frame(ray.origin - self.center);
        let d = frame(ray.direction / scale);
        let (big, small) = (self.swept_radius, self.tube_radius);
        // (|p|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + y^2), p = o + s d.
        let od = o.dot(d);
        let oo = o.length_squared();
        let k = oo + big * big - small * small;
        let four_r2 = 4.0 * big * big;
        let coefficients = [
            k * k - four_r2 * (o.x * o.x + o.y * o.y),
            4.0 * k * od - 2.0 * four_r2 * (o.x * d.x + o.y * d.y),
            2.0 * k + 4.0 * od * od - four_r2 * (d.x * d.x + d.y * d.y),
            4.0 * od,
            1.0,
        ];
        // Only where the ray is inside the torus's bounding sphere and
        // the slab of the tube's height can it meet the torus: search
        // there alone. Seen from aside, a flat ring leaves a short stretch.
        // (Padded: the sphere touches the torus all round its equator, the
        // slab all round its top and bottom.)
        let bound = (big.abs() + small) * 1.001;
        let (enter, leave) = quadratic(1.0, 2.0 * od, oo - bound * bound)?;
        let half_height = small * 1.001;
        let (into_slab, out_of_slab) = if d.z != 0.0 {
            let (a, b) = ((-half_height - o.z) / d.z, (half_height - o.z) / d.z);
            (a.min(b), a.max(b))
        } else if o.z.abs() <= half_height {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            return None;
        };
        let s = smallest_root_above(
            &coefficients,
            (t_min * scale).max(enter).max(into_slab),
            (t_max * scale).min(leave).min(out_of_slab),
        )?;
        let p = o + d * s;
        let ring = DVec3::new(p.x, p.y, 0.0)
            .try_normalize()
            .unwrap_or(DVec3::X)
            * big;
        let local_normal = (p - ring).try_normalize()?;
        let normal = self.across[0] * local_normal.x
            + self.across[1] * local_normal.y
            + self.up * local_normal.z;
        let uv = if with_uv {
            DVec2::new(
                p.y.atan2(p.x) / std::f64::consts::TAU + 0.5,
                local_normal
                    .z
                    .atan2(DVec3::new(p.x, p.y, 0.0).length() - big)
                    / std::f64::consts::TAU
                    + 0.5,
            )
        } else {
            DVec2::ZERO
        };
        Some(ShapeHit {
            t: s / scale,
            normal,
            uv,
        })
    }
}

/// Spheres of influence whose fields add up; the surface is where the sum
/// equals the threshold. Each element contributes
/// `strength * (1 - r^2/R^2)^2` within its radius R, a quartic along a ray,
/// so between the points where the ray enters or leaves an element the sum
/// is one quartic to solve.
/// How many of a blob's elements a ray keeps its quartics for, on the
/// stack.
const BLOB_CACHE: usize = 16;

#[derive(Clone, Debug, PartialEq)]
pub struct Blob {
    threshold: f64,
    elements: Box<[raykit_scene::objects::BlobElement]>,
}

fn blob(threshold: f64, elements: &[raykit_scene::objects::BlobElement]) -> Shape {
    let elements: Box<[_]> = elements
        .iter()
        .filter(|e| e.radius > 0.0 && e.strength != 0.0 && e.center.is_finite())
        .copied()
        .collect();
    if elements.is_empty() {
        return Shape::Nothing;
    }
    Shape::Blob(Blob {
        threshold,
        elements,
    })
}

/// What one element of a blob adds to the field along a ray.
#[derive(Clone, Copy)]
struct Influence {
    /// Where the ray is inside the element's sphere.
    interval: [f64; 2],
    /// The element's field there, by the ray's parameter.
    quartic: [f64; 5],
    /// The most the element adds anywhere along the ray.
    peak: f64,
    /// 1 - r^2/R^2 by the ray's parameter (constant term first), whose
    /// square the field is, times the strength.
    falloff: [f64; 3],
    /// The strength where it is positive, else 0: what may add to the
    /// field.
    adding: f64,
}

impl Influence {
    /// The most the element adds between `start` and `end`, inside its
    /// sphere: where the falloff, a downward parabola, comes nearest its
    /// top.
    fn most_between(&self, start: f64, end: f64) -> f64 {
        let [g0, g1, g2] = self.falloff;
        if g2 >= 0.0 {
            return self.peak;
        }
        let t = (-g1 / (2.0 * g2)).clamp(start, end);
        let g = g0 + t * (g1 + t * g2);
        // (NaN, from an unbounded stretch, leaves the peak.)
        self.peak.min(self.adding * g * g)
    }
}

/// How far below the threshold a stretch's bound on the field must be to
/// pass it over: much more than the bound's rounding.
const BLOB_BOUND_MARGIN: f64 = 1e-6;

impl Blob {
    /// What element `e` adds to the field along `ray`; `None` where the
    /// ray misses its sphere.
    fn along(&self, e: &raykit_scene::objects::BlobElement, ray: &Ray) -> Option<Influence> {
        let offset = ray.origin - e.center;
        let a = ray.direction.length_squared();
        let b = 2.0 * offset.dot(ray.direction);
        let c = offset.length_squared();
        let r2 = e.radius * e.radius;
        let (enter, leave) = quadratic(a, b, c - r2)?;
        let (g0, g1, g2) = (1.0 - c / r2, -b / r2, -a / r2);
        let s = e.strength;
        // g is largest where the ray comes closest to the centre.
        let closest = if g2 < 0.0 {
            g0 - g1 * g1 / (4.0 * g2)
        } else {
            1.0
        };
        Some(Influence {
            interval: [enter, leave],
            quartic: [
                s * g0 * g0,
                s * 2.0 * g0 * g1,
                s * (g1 * g1 + 2.0 * g0 * g2),
                s * 2.0 * g1 * g2,
                s * g2 * g2,
            ],
            peak: s.max(0.0) * closest * closest,
            falloff: [g0, g1, g2],
            adding: s.max(0.0),
        })
    }

    #[inline(never)]
    fn hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        // Each element's interval and quartic along the ray, worked out
        // once for the first BLOB_CACHE elements rather than twice per
        // segment (later ones, in large blobs, are worked out each time).
        let mut cache = [None; BLOB_CACHE];
        for (slot, e) in cache.iter_mut().zip(self.elements.iter()) {
            *slot = self.along(e, ray);
        }
        let along = |i: usize| match cache.get(i) {
            Some(cached) => *cached,
            None => self.along(&self.elements[i], ray),
        };
        // Walk the segments between consecutive entry and exit points; no
        // list of them is kept, so the next one is found by a scan.
        let mut start = t_min;
        for _ in 0..2 * self.elements.len() + 1 {
            if start >= t_max {
                return None;
            }
            let mut end = t_max;
            for i in 0..self.elements.len() {
                if let Some(influence) = along(i) {
                    for t in influence.interval {
                        if t > start && t < end {
                            end = t;
                        }
                    }
                }
            }
            let middle = 0.5 * (start + end);
            let mut sum = [-self.threshold, 0.0, 0.0, 0.0, 0.0];
            let (mut most, mut most_here) = (0.0, 0.0);
            for i in 0..self.elements.len() {
                if let Some(influence) = along(i) {
                    let [enter, leave] = influence.interval;
                    if enter <= middle && middle <= leave {
                        for (total, c) in sum.iter_mut().zip(influence.quartic) {
                            *total += c;
                        }
                        most += influence.peak;
                        most_here += influence.most_between(start, end);
                    }
                }
            }
            // Where the field cannot reach the threshold there is no root
            // to look for: anywhere along the ray, or (clear of rounding)
            // in this stretch.
            let margin = BLOB_BOUND_MARGIN * self.threshold.abs().max(1.0);
            if most >= self.threshold
                && most_here >= self.threshold - margin
                && sum[1..].iter().any(|c| *c != 0.0)
            {
                if let Some(t) = smallest_root_above(&sum, start, end) {
                    let p = ray.at(t);
                    let mut outward = DVec3::ZERO;
                    for e in self.elements.iter() {
                        let d = p - e.center;
                        let g = 1.0 - d.length_squared() / (e.radius * e.radius);
                        if g > 0.0 {
                            outward += d * (e.strength * g / (e.radius * e.radius));
                        }
                    }
                    return Some(ShapeHit {
                        t,
                        normal: outward
                            .try_normalize()
                            .unwrap_or(-ray.direction.normalize_or_zero()),
                        uv: DVec2::ZERO,
                    });
                }
            }
            if end >= t_max {
                return None;
            }
            start = end;
        }
        None
    }
}

/// The smallest root in `(low, high)` of the polynomial with `coefficients`
/// (constant term first), found by bracketing sign changes between the
/// roots of its derivative and refining each by bisection: slower than a
/// closed form but never loses a root to cancellation.
fn smallest_root_above(coefficients: &[f64; 5], low: f64, high: f64) -> Option<f64> {
    let eval = |c: &[f64], x: f64| c.iter().rev().fold(0.0, |acc, c| acc * x + c);
    // Roots of a quartic are bounded by Cauchy's bound.
    let lead = coefficients[4];
    let bound = if lead != 0.0 {
        1.0 + coefficients[..4]
            .iter()
            .fold(0.0f64, |m, c| m.max((c / lead).abs()))
    } else {
        f64::INFINITY
    };
    let (low, high) = (low.max(-bound), high.min(bound));
    if low >= high {
        return None;
    }
    let derivative = [
        coefficients[1],
        2.0 * coefficients[2],
        3.0 * coefficients[3],
        4.0 * coefficients[4],
    ];
    let second = [derivative[1], 2.0 * derivative[2], 3.0 * derivative[3]];
    // Critical points of the derivative (from the quadratic second
    // derivative), then of the quartic inside each monotone piece of it.
    let mut breaks = [low, high, high, high, high, high];
    let mut count = 1;
    if let Some((a, b)) = quadratic(second[2], second[1], second[0]) {
        for x in [a, b] {
            if x > low && x < high {
                breaks[count] = x;
                count += 1;
            }
        }
    }
    breaks[count] = high;
    count += 1;
    breaks[..count].sort_by(|a, b| a.total_cmp(b));
    // Each monotone piece of the derivative holds at most one extreme of
    // the quartic, and the quartic is monotone between extremes: walking
    // the pieces in order, the first stretch between extremes where it
    // changes sign holds the smallest root, and later extremes are never
    // needed.
    let mut from = low;
    for pair in breaks[..count].windows(2) {
        // The derivative's roots only split the search into monotone
        // pieces: they need not be exact.
        if let Some(extreme) = bisect(&derivative, pair[0], pair[1], 1e-6, &eval) {
            if let Some(root) = bisect(coefficients, from, extreme, 1e-12, &eval) {
                return Some(root).filter(|x| *x > low);
            }
            from = extreme;
        }
    }
    bisect(coefficients, from, high, 1e-12, &eval).filter(|x| *x > low)
}

/// A root of the polynomial `c` in `[a, b]` where it changes sign, by the
/// Illinois variant of regula falsi: bracketed like bisection, but
/// converging superlinearly.
fn bisect(
    c: &[f64],
    mut a: f64,
    mut b: f64,
    tolerance: f64,
    eval: &impl Fn(&[f64], f64) -> f64,
) -> Option<f64> {
    let (mut fa, mut fb) = (eval(c, a), eval(c, b));
    if fa == 0.0 {
        return Some(a);
    }
    if fa.signum() == fb.signum() || !(fa.is_finite() && fb.is_finite()) {
        return None;
    }
    let mut side = 0;
    for _ in 0..60 {
        let x = (a * fb - b * fa) / (fb - fa);
        let x = if x > a && x < b { x } else { 0.5 * (a + b) };
        let fx = eval(c, x);
        if fx == 0.0 || (b - a) < tolerance * (1.0 + x.abs()) {
            return Some(x);
        }
        if fx.signum() == fb.signum() {
            b = x;
            fb = fx;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = x;
            fa = fx;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Some(0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use raykit_scene::objects::BlobElement;

    #[test]
    fn a_blob_elements_bound_on_a_stretch_holds_its_field_there() {
        let element = BlobElement {
            strength: 2.0,
            radius: 1.5,
            center: DVec3::new(0.3, 0.1, 0.0),
        };
        let blob = Blob {
            threshold: 0.5,
            elements: [element].into(),
        };
        let ray = Ray::new(DVec3::new(-4.0, 0.0, 0.2), DVec3::new(1.0, 0.05, 0.0));
        let influence = blob.along(&element, &ray).expect("through the sphere");
        let [enter, leave] = influence.interval;
        let field = |t: f64| {
            let c = influence.quartic;
            c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * c[4])))
        };
        // Stretches before, around and after the nearest point.
        let cuts = [0.0, 0.1, 0.45, 0.5, 0.55, 0.9, 1.0].map(|f| enter + f * (leave - enter));
        for pair in cuts.windows(2) {
            let bound = influence.most_between(pair[0], pair[1]);
            assert!(bound <= influence.peak);
            let samples = (0..=100).map(|k| pair[0] + (pair[1] - pair[0]) * f64::from(k) / 100.0);
            let highest = samples.map(field).fold(f64::MIN, f64::max);
            assert!(highest <= bound + 1e-12, "{pair:?}: {highest} > {bound}");
            assert!(highest >= bound - 1e-3, "{pair:?}: {bound} is loose");
        }
    }
}
