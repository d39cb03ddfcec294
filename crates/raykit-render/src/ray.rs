//! Rays and axis-aligned boxes.

use glam::{DAffine3, DVec3};

/// The smallest distance along a ray at which a hit counts, so that a ray
/// leaving a surface does not hit that surface again (rayshade's EPSILON).
pub const EPSILON: f64 = 1e-5;

#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: DVec3,
    /// Not necessarily of unit length in an object's space: distances along
    /// a transformed ray are then the world's.
    pub direction: DVec3,
    /// 1 / `direction`, per component: bounding boxes test rays against
    /// it, many times a ray.
    pub inverse_direction: DVec3,
    /// Which of the shutter's moments the ray samples, for motion blur
    /// (see [`crate::world::MOTION_SLICES`]).
    pub moment: usize,
}

impl Ray {
    pub fn new(origin: DVec3, direction: DVec3) -> Self {
        Ray {
            origin,
            direction,
            inverse_direction: direction.recip(),
            moment: 0,
        }
    }

    /// A ray spawned by this one (reflected, refracted, towards a light):
    /// at the same moment.
    pub fn spawn(&self, origin: DVec3, direction: DVec3) -> Ray {
        Ray {
            moment: self.moment,
            ..Ray::new(origin, direction)
        }
    }

    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.direction * t
    }

    pub fn transformed(&self, matrix: &DAffine3) -> Ray {
        Ray {
            moment: self.moment,
            ..Ray::new(
                matrix.transform_point3(self.origin),
                matrix.transform_vector3(self.direction),
            )
        }
    }
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    pub fn from_points(points: impl IntoIterator<Item = DVec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, Aabb::with_point)
    }

    pub fn with_point(self, point: DVec3) -> Aabb {
        Aabb {
            min: self.min.min(point),
            max: self.max.max(point),
        }
    }

    pub fn union(self, other: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    pub fn intersection(self, other: Aabb) -> Aabb {
        Aabb {
            min: self.min.max(other.min),
            max: self.max.min(other.max),
        }
    }

    pub fn padded(self, amount: f64) -> Aabb {
        Aabb {
            min: self.min - DVec3::splat(amount),
            max: self.max + DVec3::splat(amount),
        }
    }

    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    pub fn corners(&self) -> [DVec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            DVec3::new(a.x, a.y, a.z),
            DVec3::new(b.x, a.y, a.z),
            DVec3::new(a.x, b.y, a.z),
            DVec3::new(b.x, b.y, a.z),
            DVec3::new(a.x, a.y, b.z),
            DVec3::new(b.x, a.y, b.z),
            DVec3::new(a.x, b.y, b.z),
            DVec3::new(b.x, b.y, b.z),
        ]
    }

    /// The box that holds this one after `matrix`.
    pub fn transformed(&self, matrix: &DAffine3) -> Aabb {
        Aabb::from_points(self.corners().map(|c| matrix.transform_point3(c)))
    }

    /// Where a ray with precomputed `inverse_direction` enters and leaves
    /// the box, clipped to `[t_min, t_max]`.
    pub fn hit(&self, origin: DVec3, inverse_direction: DVec3, t_min: f64, t_max: f64) -> bool {
        let t0 = (self.min - origin) * inverse_direction;
        let t1 = (self.max - origin) * inverse_direction;
        // min/max ignore a NaN operand (0 * inf), which keeps axis-parallel
        // rays through a slab's face correct.
        let near = t0.min(t1).max_element();
        let far = t0.max(t1).min_element();
        // Clipped as `f64::max` and `f64::min` would (a NaN gives way to
        // the limit, which is never NaN), in one instruction each.
        let near = if near > t_min { near } else { t_min };
        let far = if far < t_max { far } else { t_max };
        near <= far
    }
}
