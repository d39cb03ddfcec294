//! rayshade's shading model: ambient, then for each light Lambert diffuse
//! and Phong specular (the mirror direction of the view ray against the
//! light's, to the power `specpow`), translucency for light from behind,
//! shadows that transparent objects lighten, then reflected and refracted
//! rays while the ray tree is deeper than `cutoff` and shallower than
//! `maxdepth`.

use glam::DVec3;
use raykit_scene::{LightKind, Scene};

use crate::atmosphere::{Atmosphere, FAR_AWAY};
use crate::ray::{Ray, EPSILON};
use crate::sampling::Rng;
use crate::textures::{HitContext, ShadingPoint};
use crate::world::World;

#[derive(Clone, Copy, Debug)]
enum Source {
    Point(DVec3),
    /// Unit vector towards the light.
    Directional(DVec3),
    Spot {
        position: DVec3,
        axis: DVec3,
        falloff: f64,
        cos_inner: f64,
        cos_outer: f64,
    },
    Extended {
        position: DVec3,
        radius: f64,
    },
    Area {
        corner: DVec3,
        u: DVec3,
        v: DVec3,
        cells: [u32; 2],
    },
}

#[derive(Clone, Copy, Debug)]
pub struct LightSource {
    source: Source,
    intensity: DVec3,
    casts_shadows: bool,
}

/// Where a light is seen from a point: unit direction towards it, the
/// distance, and the intensity arriving before shadows.
struct Illumination {
    direction: DVec3,
    distance: f64,
    color: DVec3,
}

impl LightSource {
    pub fn from_scene(scene: &Scene) -> Vec<LightSource> {
        let fallback = scene.fallback_light();
        scene
            .light_sources()
            .chain(fallback.as_ref())
            .filter_map(|light| {
                let source = match light.kind {
                    LightKind::Ambient => return None,
                    LightKind::Point { position } => Source::Point(position),
                    LightKind::Directional { direction } => {
                        Source::Directional(direction.try_normalize()?)
                    }
                    LightKind::Spot {
                        from,
                        to,
                        falloff,
                        inner_angle,
                        outer_angle,
                        ..
                    } => Source::Spot {
                        position: from,
                        axis: (to - from).try_normalize()?,
                        falloff,
                        cos_inner: inner_angle.to_radians().cos(),
                        cos_outer: outer_angle.to_radians().cos(),
                    },
                    LightKind::Extended { radius, position } => Source::Extended {
                        position,
                        radius: radius.abs(),
                    },
                    LightKind::Area {
                        corner,
                        u_corner,
                        u_samples,
                        v_corner,
                        v_samples,
                    } => Source::Area {
                        corner,
                        u: u_corner - corner,
                        v: v_corner - corner,
                        cells: [u_samples, v_samples].map(|n| n.clamp(1, 64) as u32),
                    },
                };
                Some(LightSource {
                    source,
                    intensity: light.intensity,
                    casts_shadows: light.casts_shadows,
                })
            })
            .collect()
    }

    /// How this light reaches `point`; `sample` picks the point of an
    /// extended or area light (its stratum and jitter), `None` its centre.
    fn illuminate(&self, point: DVec3, sample: Option<(u32, &mut Rng)>) -> Option<Illumination> {
        let towards = |position: DVec3, color: DVec3| {
            let offset = position - point;
            let distance = offset.length();
            (distance > 0.0).then(|| Illumination {
                direction: offset / distance,
                distance,
                color,
            })
        };
        match self.source {
            Source::Point(position) => towards(position, self.intensity),
            Source::Directional(direction) => Some(Illumination {
                direction,
                distance: f64::INFINITY,
                color: self.intensity,
            }),
            Source::Spot {
                position,
                axis,
                falloff,
                cos_inner,
                cos_outer,
            } => {
                let lit = towards(position, self.intensity)?;
                let cos = -lit.direction.dot(axis);
                if cos <= 0.0 || cos < cos_outer {
                    return None;
                }
                let mut attenuation = cos.powf(falloff);
                if cos < cos_inner {
                    // A smooth ramp from the outer angle's edge to the inner.
                    let t = ((cos - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
                    attenuation *= t * t * (3.0 - 2.0 * t);
                }
                Some(Illumination {
                    color: self.intensity * attenuation,
                    ..lit
                })
            }
            Source::Extended { position, radius } => {
                let target = match sample {
                    Some((_, rng)) if radius > 0.0 => {
                        // A point of the disc the sphere shows the point.
                        let axis = (position - point).try_normalize()?;
                        let (a, b) = axis.any_orthonormal_pair();
                        let r = radius * rng.uniform().sqrt();
                        let angle = std::f64::consts::TAU * rng.uniform();
                        position + a * (r * angle.cos()) + b * (r * angle.sin())
                    }
                    _ => position,
                };
                towards(target, self.intensity)
            }
            Source::Area {
                corner,
                u,
                v,
                cells,
            } => {
                let (su, sv) = match sample {
                    Some((index, rng)) => {
                        let cell = index % (cells[0] * cells[1]);
                        (
                            ((cell % cells[0]) as f64 + rng.uniform()) / cells[0] as f64,
                            ((cell / cells[0]) as f64 + rng.uniform()) / cells[1] as f64,
                        )
                    }
                    None => (0.5, 0.5),
                };
                towards(corner + u * su + v * sv, self.intensity)
            }
        }
    }
}

/// What shading needs that does not change from ray to ray.
pub struct Tracer<'w> {
    pub world: &'w World,
    pub lights: Vec<LightSource>,
    pub ambient_light: DVec3,
    pub background: DVec3,
    pub max_depth: u32,
    pub cutoff: f64,
    pub transparent_shadows: bool,
    pub shadows: bool,
    pub soft_shadows: bool,
    pub atmosphere_index: f64,
    pub atmosphere: Atmosphere,
    /// The strata along a side of a pixel, which gloss spreads over.
    pub samples_per_side: u32,
}

/// How many surfaces a shadow ray looks through before calling it dark.
const MAX_SHADOW_SURFACES: usize = 32;

impl<'w> Tracer<'w> {
    pub fn new(
        scene: &Scene,
        world: &'w World,
        max_depth: u32,
        samples_per_side: u32,
        preview: bool,
    ) -> Tracer<'w> {
        let cutoff = scene.render.cutoff.value.max_element();
        Tracer {
            world,
            lights: LightSource::from_scene(scene),
            ambient_light: scene.ambient_light.value,
            background: scene.render.background.value,
            max_depth,
            cutoff: if cutoff.is_finite() { cutoff } else { 0.0 },
            transparent_shadows: scene.render.transparent_shadows(),
            shadows: true,
            soft_shadows: !preview,
            atmosphere_index: scene.atmosphere.index.value,
            atmosphere: Atmosphere::from_scene(scene),
            samples_per_side,
        }
    }

    /// The colour seen along `ray` (unit direction); `weight` is how much
    /// it counts in the pixel, for `cutoff`; `inside` is how many
    /// transparent objects the ray is in (the atmosphere acts only on rays
    /// in none); `sample` is the index of the pixel sample, which strata of
    /// area lights and gloss follow.
    pub fn trace(
        &self,
        ray: &Ray,
        depth: u32,
        weight: f64,
        inside: u32,
        sample: u32,
        rng: &mut Rng,
    ) -> DVec3 {
        let Some(hit) = self.world.hit(ray, EPSILON, f64::INFINITY) else {
            return if inside == 0 {
                self.atmosphere.apply(ray, FAR_AWAY, self.background)
            } else {
                self.background
            };
        };
        let point = ray.at(hit.t);
        let material = &self.world.materials[hit.material as usize];
        let entering = ray.direction.dot(hit.normal) < 0.0;
        // Surfaces are lit on whichever side the ray sees. rayshade turns
        // the normal towards the ray before textures bend it, and never
        // after: a bump may tilt it past the horizon, as in its pictures.
        let facing = if entering { hit.normal } else { -hit.normal };
        // Textures change a copy of the surface; without any, it is read
        // where it is.
        let shaded;
        let (surface, normal) = if material.textures.is_empty() {
            (&material.surface, facing)
        } else {
            let mut shading = ShadingPoint {
                surface: material.surface,
                normal: facing,
            };
            let mut context = HitContext {
                ray,
                uv: hit.uv,
                u_direction: hit.u_direction,
                sample,
                samples_per_side: self.samples_per_side,
                rng: &mut *rng,
            };
            for texture in material.textures.iter() {
                texture.apply(point, &mut context, &mut shading);
            }
            shaded = shading;
            (&shaded.surface, shaded.normal)
        };
        let mut color = surface.ambient * self.ambient_light;
        let mirror = ray.direction - 2.0 * ray.direction.dot(normal) * normal;
        for light in &self.lights {
            let jitter = self.soft_shadows.then_some((sample, &mut *rng));
            let Some(lit) = light.illuminate(point, jitter) else {
                continue;
            };
            let cos = normal.dot(lit.direction);
            let front = cos > 0.0;
            if !front && surface.translucency <= 0.0 {
                continue;
            }
            let mut arriving = lit.color;
            if self.shadows && light.casts_shadows {
                arriving *= self.light_through(&ray.spawn(point, lit.direction), lit.distance);
                if arriving == DVec3::ZERO {
                    continue;
                }
            }
            if front {
                color += surface.diffuse * arriving * cos;
                let highlight = mirror.dot(lit.direction);
                if highlight > 0.0 && surface.specular != DVec3::ZERO {
                    color += surface.specular * arriving * highlight.powf(surface.specpow);
                }
            } else {
                color += surface.translucent_color * arriving * (-cos * surface.translucency);
                let through = ray.direction.dot(lit.direction);
                if through > 0.0 {
                    color += arriving
                        * (surface.translucency * through.powf(surface.translucent_specpow));
                }
            }
        }
        if depth < self.max_depth {
            let reflect_weight = weight * surface.reflect * surface.specular.max_element();
            if surface.reflect > 0.0 && reflect_weight > self.cutoff {
                let reflected = ray.spawn(point, mirror);
                color += surface.specular
                    * surface.reflect
                    * self.trace(&reflected, depth + 1, reflect_weight, inside, sample, rng);
            }
            let transmit_weight = weight * surface.transp * surface.body.max_element();
            if surface.transp > 0.0 && transmit_weight > self.cutoff {
                let index = if surface.index > 0.0 && surface.index.is_finite() {
                    surface.index
                } else {
                    self.atmosphere_index
                };
                let ratio = if entering {
                    self.atmosphere_index / index
                } else {
                    index / self.atmosphere_index
                };
                let (direction, inside) = match refract(ray.direction, normal, ratio) {
                    Some(direction) if entering => (direction, inside + 1),
                    Some(direction) => (direction, inside.saturating_sub(1)),
                    // Total internal reflection: the ray stays where it is.
                    None => (mirror, inside),
                };
                let transmitted = ray.spawn(point, direction);
                color += surface.body
                    * surface.transp
                    * self.trace(
                        &transmitted,
                        depth + 1,
                        transmit_weight,
                        inside,
                        sample,
                        rng,
                    );
            }
        }
        if !entering && surface.transp > 0.0 && surface.extinct > 0.0 && surface.extinct < 1.0 {
            // The ray came through the object's inside: the Guide's
            // extinction, the coefficient to the power of the distance.
            // (0, the unset value, means no extinction.)
            color *= surface.extinct.powf(hit.t);
        }
        if inside == 0 {
            self.atmosphere.apply(ray, hit.t, color)
        } else {
            color
        }
    }

    /// The fraction of light that gets along `ray` to a light at
    /// `distance`.
    fn light_through(&self, ray: &Ray, distance: f64) -> DVec3 {
        let mut passed = DVec3::ONE;
        let mut surfaces = 0;
        // The dimming of each surface multiplies, so the crossings can be
        // taken in any order: one pass over the objects, which stops at
        // the first opaque one.
        let lit = self.world.each_crossing(ray, EPSILON, distance, |hit| {
            surfaces += 1;
            let surface = &self.world.materials[hit.material as usize].surface;
            if !surface.noshadow {
                if surface.transp <= 0.0 || !self.transparent_shadows {
                    return false;
                }
                passed *= surface.body * surface.transp;
                if passed.max_element() < self.cutoff {
                    return false;
                }
            }
            surfaces < MAX_SHADOW_SURFACES
        });
        if lit {
            passed
        } else {
            DVec3::ZERO
        }
    }
}

/// The refracted direction of unit `incident` through a surface with unit
/// `normal` facing it, for index ratio n1/n2; `None` on total internal
/// reflection.
pub fn refract(incident: DVec3, normal: DVec3, ratio: f64) -> Option<DVec3> {
    let cos_in = -incident.dot(normal);
    let k = 1.0 - ratio * ratio * (1.0 - cos_in * cos_in);
    (k >= 0.0).then(|| (incident * ratio + normal * (ratio * cos_in - k.sqrt())).normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refraction_bends_towards_the_normal_entering_glass() {
        let incident = DVec3::new(1.0, 0.0, -1.0).normalize();
        let out = refract(incident, DVec3::Z, 1.0 / 1.5).unwrap();
        let sin_in = incident.x;
        assert!((out.x - sin_in / 1.5).abs() < 1e-12);
        assert!((refract(incident, DVec3::Z, 1.0).unwrap() - incident).length() < 1e-12);
        // Beyond the critical angle from inside: total internal reflection.
        assert!(refract(incident, DVec3::Z, 1.5).is_none());
    }
}
