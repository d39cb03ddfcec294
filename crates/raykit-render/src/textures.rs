//! Textures (Guide, chapter 8): each changes the surface at a point, or
//! bends the normal, in its own space.
//!
//! The solid textures follow rayshade 4.0's definitions on rayshade's own
//! noise ([`crate::noise`]), so they draw the patterns rayshade draws.

use std::sync::Arc;

use glam::{DAffine3, DMat3, DVec2, DVec3};
use raykit_diagnostics::Diagnostic;
use raykit_scene::textures::{ImageTexture, Mapping};
use raykit_scene::{MappingKind, Scene, SurfaceAttributes, Texture, TextureKind};

use crate::files::{Colormap, PlainImage};
use crate::noise;
use crate::ray::Ray;
use crate::sampling::Rng;
use crate::Resources;

#[derive(Clone, Debug)]
pub enum Pattern {
    Checker(SurfaceAttributes),
    Bump(f64),
    Marble(Option<Arc<Colormap>>),
    Wood,
    Fbm {
        offset: f64,
        scale: f64,
        omega: f64,
        lambda: f64,
        octaves: i32,
        threshold: f64,
        colormap: Option<Arc<Colormap>>,
    },
    FbmBump {
        offset: f64,
        scale: f64,
        omega: f64,
        lambda: f64,
        octaves: i32,
    },
    Blotch {
        blend: f64,
        surface: SurfaceAttributes,
    },
    Stripe {
        surface: SurfaceAttributes,
        width: f64,
        bump: f64,
        mapping: Mapping,
    },
    Image {
        image: Arc<PlainImage>,
        texture: Box<ImageTexture>,
        /// The surface the image changes, when `textsurf` names one.
        textsurf: Option<SurfaceAttributes>,
    },
    /// The normal tilted by up to `spread` (1 - glossiness) across it.
    Gloss {
        spread: f64,
    },
    Cloud(Box<Cloud>),
    Sky {
        scale: f64,
        omega: f64,
        lambda: f64,
        octaves: i32,
        cthresh: f64,
        lthresh: f64,
    },
    Windy(Wind),
    Mount {
        colormap: Arc<Colormap>,
        turbulence: f64,
        slope: f64,
        /// Takes world normals into the textured object's space, where
        /// rayshade reads the slope.
        normal_to_object: DMat3,
    },
}

/// rayshade's wind-blown ripples: a bump of noise at rising frequencies,
/// scaled by a wind field of chaos (1 when `chaos_scale` is 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    /// How much the ripples bend the normal.
    pub scale: f64,
    pub wind_scale: f64,
    pub chaos_scale: f64,
    pub bump_scale: f64,
    pub octaves: i32,
    /// The frequency and amplitude factors between octaves.
    pub tscale: f64,
    pub hscale: f64,
    pub offset: f64,
}

/// Gardner's cloud on a unit sphere: fBm fading towards the sphere's limb.
#[derive(Clone, Debug)]
pub struct Cloud {
    scale: f64,
    omega: f64,
    lambda: f64,
    octaves: i32,
    cthresh: f64,
    /// lthresh - cthresh.
    range: f64,
    transcale: f64,
    /// rayshade's `1 / (1 - beta)` for beta = 1 + 2H, which maps a sample
    /// of fBm into [0, 1].
    maxval: f64,
    /// Into the space of the primitive the texture is on, where the limb
    /// is seen: set for each primitive by [`TextureUse::on_primitive`].
    primitive_from_world: DAffine3,
}

/// A texture as placed: its pattern and the matrix from the world into
/// its space.
#[derive(Clone, Debug)]
pub struct TextureUse {
    pub pattern: Pattern,
    pub texture_from_world: DAffine3,
    /// Where the uv textures (stripe, image) read their coordinates.
    pub uv_space: Option<Box<UvSpace>>,
}

/// rayshade's way to a uv texture's coordinates: the mapping reads the
/// point in the space the texture was attached in (not moved by the
/// texture's own transformation), and then that transformation, inverted,
/// moves the point (u, v, 0) in the uv plane.
#[derive(Clone, Debug)]
pub struct UvSpace {
    object_from_world: DAffine3,
    world_from_object: DMat3,
    uv_from_mapped: DAffine3,
    /// The texture's own linear part: rayshade mixes the directions of u
    /// and v (and the normal) by its rows.
    texture: DMat3,
}

impl UvSpace {
    pub fn new(world_from_object: DAffine3, texture: DAffine3) -> UvSpace {
        UvSpace {
            object_from_world: world_from_object.inverse(),
            world_from_object: world_from_object.matrix3,
            uv_from_mapped: texture.inverse(),
            texture: texture.matrix3,
        }
    }
}

/// The coordinates of a point on a surface and the directions, in the
/// world, in which they grow.
struct SurfaceCoordinates {
    uv: DVec2,
    du: DVec3,
    dv: DVec3,
}

/// The surface and normal at a point, as textures change them.
pub struct ShadingPoint {
    pub surface: SurfaceAttributes,
    pub normal: DVec3,
}

/// What a texture may need to know of a hit besides its point.
pub struct HitContext<'a> {
    /// The ray that hit, in the world.
    pub ray: &'a Ray,
    /// The primitive's own surface coordinates at the hit.
    pub uv: DVec2,
    /// The direction in the world in which the primitive's u grows.
    pub u_direction: DVec3,
    /// The pixel sample's stratum, of `samples_per_side` squared.
    pub sample: u32,
    pub samples_per_side: u32,
    pub rng: &'a mut Rng,
}

pub fn prepare_texture(
    texture: &Texture,
    scene: &Scene,
    resources: &Resources,
    world_from_object: DAffine3,
) -> Result<TextureUse, Box<Diagnostic>> {
    let surface = |id: Option<raykit_scene::SurfaceId>| {
        scene
            .surface(id.unwrap_or(raykit_scene::SurfaceId::DEFAULT))
            .attributes
    };
    let colormap = |name: &str| resources.colormap(name, texture.span);
    let optional_colormap =
        |name: &Option<raykit_scene::SmolStr>| name.as_deref().map(colormap).transpose();
    let octaves = |octaves: i32| octaves.clamp(0, 32);
    let pattern = match &texture.kind {
        TextureKind::Checker { surface: id } => Pattern::Checker(surface(*id)),
        TextureKind::Bump { scale } => Pattern::Bump(*scale),
        TextureKind::Marble { colormap: name } => Pattern::Marble(optional_colormap(name)?),
        TextureKind::Wood => Pattern::Wood,
        TextureKind::Fbm {
            offset,
            scale,
            h,
            lambda,
            octaves: count,
            threshold,
            colormap: name,
        } => Pattern::Fbm {
            offset: *offset,
            scale: *scale,
            omega: noise::fbm_omega(*h, *lambda),
            lambda: *lambda,
            octaves: octaves(*count),
            threshold: *threshold,
            colormap: optional_colormap(name)?,
        },
        TextureKind::FbmBump {
            offset,
            scale,
            h,
            lambda,
            octaves: count,
        } => Pattern::FbmBump {
            offset: *offset,
            scale: *scale,
            omega: noise::fbm_omega(*h, *lambda),
            lambda: *lambda,
            octaves: octaves(*count),
        },
        TextureKind::Blotch { blend, surface: id } => Pattern::Blotch {
            blend: *blend,
            surface: surface(*id),
        },
        TextureKind::Stripe {
            surface: id,
            width,
            bump,
            mapping,
        } => Pattern::Stripe {
            surface: surface(*id),
            width: *width,
            bump: *bump,
            mapping: *mapping,
        },
        TextureKind::Image(image) => Pattern::Image {
            image: resources.image(&image.file, texture.span)?,
            textsurf: image.textsurf.map(|id| surface(Some(id))),
            texture: image.clone(),
        },
        TextureKind::Gloss { glossiness } => Pattern::Gloss {
            spread: 1.0 - glossiness,
        },
        TextureKind::Cloud {
            scale,
            h,
            lambda,
            octaves: count,
            cthresh,
            lthresh,
            transcale,
        } => Pattern::Cloud(Box::new(Cloud {
            scale: *scale,
            omega: noise::fbm_omega(*h, *lambda),
            lambda: *lambda,
            octaves: octaves(*count),
            cthresh: *cthresh,
            range: lthresh - cthresh,
            transcale: *transcale,
            maxval: 1.0 / (1.0 - (1.0 + 2.0 * h)),
            primitive_from_world: world_from_object.inverse(),
        })),
        TextureKind::Sky {
            scale,
            h,
            lambda,
            octaves: count,
            cthresh,
            lthresh,
        } => Pattern::Sky {
            scale: *scale,
            omega: noise::fbm_omega(*h, *lambda),
            lambda: *lambda,
            octaves: octaves(*count),
            cthresh: *cthresh,
            lthresh: *lthresh,
        },
        TextureKind::Windy {
            scale,
            wind_scale,
            chaos_scale,
            bump_scale,
            octaves: count,
            tscale,
            hscale,
            offset,
        } => Pattern::Windy(Wind {
            scale: *scale,
            wind_scale: *wind_scale,
            chaos_scale: *chaos_scale,
            bump_scale: *bump_scale,
            octaves: octaves(*count),
            tscale: *tscale,
            hscale: *hscale,
            offset: *offset,
        }),
        TextureKind::Mount {
            colormap: name,
            turbulence,
            slope,
        } => Pattern::Mount {
            colormap: colormap(name)?,
            turbulence: *turbulence,
            slope: *slope,
            normal_to_object: world_from_object.matrix3.transpose(),
        },
    };
    let world_from_texture = match &texture.transform {
        Some(transform) => world_from_object * transform.matrix,
        None => world_from_object,
    };
    let texture_matrix = texture
        .transform
        .as_ref()
        .map_or(DAffine3::IDENTITY, |t| t.matrix);
    let uv_space = matches!(pattern, Pattern::Stripe { .. } | Pattern::Image { .. })
        .then(|| Box::new(UvSpace::new(world_from_object, texture_matrix)));
    Ok(TextureUse {
        pattern,
        texture_from_world: world_from_texture.inverse(),
        uv_space,
    })
}

impl TextureUse {
    /// This texture as used on a primitive placed by `world_from_primitive`.
    pub fn on_primitive(&self, world_from_primitive: &DAffine3) -> TextureUse {
        let mut placed = self.clone();
        if let Pattern::Cloud(cloud) = &mut placed.pattern {
            cloud.primitive_from_world = world_from_primitive.inverse();
        }
        placed
    }

    /// Whether the texture reads the primitive's own uv coordinates.
    pub fn maps_by_uv(&self) -> bool {
        match &self.pattern {
            Pattern::Stripe { mapping, .. } => mapping.kind == MappingKind::Uv,
            Pattern::Image { texture, .. } => texture.mapping.kind == MappingKind::Uv,
            _ => false,
        }
    }

    /// The uv coordinates of a uv texture at `world`, as rayshade finds
    /// them (see [`UvSpace`]).
    fn surface_coordinates(
        &self,
        mapping: &Mapping,
        world: DVec3,
        hit: &HitContext<'_>,
        normal: DVec3,
    ) -> SurfaceCoordinates {
        let Some(space) = &self.uv_space else {
            return SurfaceCoordinates {
                uv: hit.uv,
                du: DVec3::X,
                dv: DVec3::Y,
            };
        };
        let (uv, du, dv) = match mapping.kind {
            MappingKind::Uv => (hit.uv, hit.u_direction, normal.cross(hit.u_direction)),
            _ => {
                let (uv, du, dv) =
                    mapped_uv(mapping, space.object_from_world.transform_point3(world));
                (
                    uv,
                    space.world_from_object * du,
                    space.world_from_object * dv,
                )
            }
        };
        let moved = space.uv_from_mapped.transform_point3(uv.extend(0.0));
        let m = space.texture;
        let mix = |row: DVec3| row.x * du + row.y * dv + row.z * normal;
        SurfaceCoordinates {
            uv: moved.truncate(),
            du: mix(m.x_axis).normalize_or_zero(),
            dv: mix(m.y_axis).normalize_or_zero(),
        }
    }

    /// Changes `point` for a hit at `world`.
    pub fn apply(&self, world: DVec3, hit: &mut HitContext<'_>, point: &mut ShadingPoint) {
        let p = self.texture_from_world.transform_point3(world);
        match &self.pattern {
            Pattern::Checker(surface) => {
                if checker_cell_is_odd(p) {
                    point.surface = *surface;
                }
            }
            Pattern::Bump(scale) => bump(point, *scale * noise::vector_noise(p)),
            Pattern::Marble(colormap) => {
                let value = marble(p);
                let color = match colormap {
                    Some(map) => map.entry(255.0 * value),
                    None => DVec3::splat(value),
                };
                scale_colour(&mut point.surface, color);
            }
            Pattern::Wood => scale_colour(&mut point.surface, wood(p)),
            Pattern::Fbm {
                offset,
                scale,
                omega,
                lambda,
                octaves,
                threshold,
                colormap,
            } => {
                let sample = noise::fbm(p, *omega, *lambda, *octaves);
                let value = if sample < *threshold {
                    *offset
                } else {
                    offset + scale * (sample - threshold)
                };
                let color = match colormap {
                    Some(map) => map.entry(255.0 * value),
                    None => DVec3::splat(value),
                };
                scale_colour(&mut point.surface, color);
            }
            Pattern::FbmBump {
                offset,
                scale,
                omega,
                lambda,
                octaves,
            } => {
                // rayshade adds the offset to each component and, unlike
                // its other bumps, leaves the normal unnormalised: longer
                // than 1, it brightens the diffuse and sharpens the
                // highlight, which its pictures show as white blotches.
                let displacement = noise::vector_fbm(p, *omega, *lambda, *octaves);
                point.normal += DVec3::splat(*offset) + displacement * *scale;
            }
            Pattern::Blotch { blend, surface } => {
                let value = noise::noise(p);
                if value > *blend {
                    let t = (value - blend) / (1.0 - blend);
                    if t.is_finite() {
                        blend_surface(&mut point.surface, surface, t);
                    }
                }
            }
            Pattern::Stripe {
                surface,
                width,
                bump,
                mapping,
            } => {
                let at = self.surface_coordinates(mapping, world, hit, point.normal);
                stripe(at, *surface, *width, *bump, point);
            }
            Pattern::Image {
                image,
                texture,
                textsurf,
            } => {
                let at = self.surface_coordinates(&texture.mapping, world, hit, point.normal);
                apply_image(image, texture, textsurf.as_ref(), at, point);
            }
            Pattern::Gloss { spread } => {
                let offset = square_point(hit.sample, hit.samples_per_side, hit.rng);
                point.normal = gloss(point.normal, *spread, offset);
            }
            Pattern::Cloud(cloud) => cloud.apply(p, hit.ray, &mut point.surface),
            Pattern::Sky {
                scale,
                omega,
                lambda,
                octaves,
                cthresh,
                lthresh,
            } => {
                let value = sky(
                    noise::fbm(p, *omega, *lambda, *octaves),
                    *omega,
                    *cthresh,
                    *lthresh,
                    *scale,
                );
                point.surface.transp = 1.0 - value;
                scale_colour(&mut point.surface, DVec3::splat(value));
            }
            Pattern::Windy(wind) => bump(point, wind.scale * wind.ripple(p)),
            Pattern::Mount {
                colormap,
                turbulence,
                slope,
                normal_to_object,
            } => {
                let up = (*normal_to_object * point.normal)
                    .try_normalize()
                    .map_or(1.0, |n| n.z);
                let height = p.z + turbulence * noise::chaos(p, 7) - slope * (1.0 - up);
                let color = colormap.entry(256.0 * height);
                point.surface.ambient *= color;
                point.surface.diffuse *= color;
                point.surface.specular *= color;
            }
        }
    }
}

/// rayshade's checker cells: along each axis the whole part of the
/// coordinate above 0, and of 1 minus it at 0 and below, so the cell at
/// 0 is 1, not 0; a point is in the texture's surface when the three add
/// up odd.
pub fn checker_cell_is_odd(p: DVec3) -> bool {
    let cell = |v: f64| {
        let whole = if v > 0.0 { v } else { 1.0 - v };
        // C converts to int by truncation; out of range it is undefined,
        // and here the largest int.
        if whole < 2_147_483_648.0 {
            whole as i64
        } else {
            i64::from(i32::MAX)
        }
    };
    (cell(p.x) + cell(p.y) + cell(p.z)) & 1 == 1
}

fn scale_colour(surface: &mut SurfaceAttributes, color: DVec3) {
    surface.diffuse *= color;
    surface.ambient *= color;
}

impl Cloud {
    fn apply(&self, p: DVec3, ray: &Ray, surface: &mut SurfaceAttributes) {
        let origin = self.primitive_from_world.transform_point3(ray.origin);
        let direction = self
            .primitive_from_world
            .transform_vector3(ray.direction)
            .normalize_or_zero();
        let distance_squared = origin.length_squared();
        if distance_squared < 1.0 + 1e-5 {
            // Seen from inside the sphere the cloud is not there.
            surface.transp = 1.0;
            surface.ambient = DVec3::ZERO;
            surface.diffuse = DVec3::ZERO;
            return;
        }
        let density = ((self.maxval + noise::fbm(p, self.omega, self.lambda, self.octaves)) * 0.5
            / self.maxval)
            .clamp(0.0, 1.0);
        // An H of 0 makes rayshade's maxval infinite and the sample NaN.
        let density = if density.is_nan() { 0.0 } else { density };
        let limb = limb(origin, direction);
        let transp = (1.0 - (density - self.cthresh - self.range * (1.0 - limb)) / self.transcale)
            .clamp(0.0, 1.0);
        let transp = if transp.is_nan() { 1.0 } else { transp };
        surface.transp = transp;
        surface.diffuse *= (1.0 - transp) * (1.0 - self.scale + self.scale * density);
        surface.ambient *= 1.0 - transp;
    }
}

/// Where a ray from `origin` (outside the unit sphere at the centre) in
/// unit `direction` looks: 1 at the sphere's centre, 0 on its limb, below 0
/// beside it.
pub fn limb(origin: DVec3, direction: DVec3) -> f64 {
    let distance = origin.length();
    let edge = (origin.length_squared() - 1.0).sqrt() / distance;
    let towards = -origin.dot(direction) / distance;
    (towards - edge) / (1.0 - edge)
}

/// The sky texture's opacity for a sample of fBm: the sample mapped into
/// [0, 1], then from `lthresh` (clear) to `cthresh` (opaque), to the power
/// `scale` when that is not 0.
pub fn sky(sample: f64, omega: f64, cthresh: f64, lthresh: f64, scale: f64) -> f64 {
    let maxval = 1.0 / (1.0 - omega);
    let value = (maxval + sample) * 0.5 / maxval;
    let value = ((value - lthresh) / (cthresh - lthresh)).clamp(0.0, 1.0);
    let value = if value.is_nan() { 0.0 } else { value };
    if scale != 0.0 {
        value.powf(scale)
    } else {
        value
    }
}

/// A point of the square [-1, 1]^2 in the `sample`-th of its
/// `side` x `side` cells, jittered: the offsets gloss spreads normals over
/// (rayshade's `UnitCirclePoint`).
pub fn square_point(sample: u32, side: u32, rng: &mut Rng) -> DVec2 {
    let side = side.max(1);
    let cell = 2.0 / f64::from(side);
    let (column, row) = (sample % side, (sample / side) % side);
    DVec2::new(
        rng.uniform() * cell - 1.0 + f64::from(column) * cell,
        rng.uniform() * cell - 1.0 + f64::from(row) * cell,
    )
}

/// The normal tilted across itself by `spread` times `offset`.
pub fn gloss(normal: DVec3, spread: f64, offset: DVec2) -> DVec3 {
    let (u, v) = normal.any_orthonormal_pair();
    (normal + spread * (offset.x * u + offset.y * v))
        .try_normalize()
        .unwrap_or(normal)
}

/// rayshade's marble: veins along z disturbed by chaos, in [0, 1].
pub fn marble(p: DVec3) -> f64 {
    let value = (8.0 * noise::chaos(p, 6) + 7.0 * p.z).sin() + 1.0;
    (0.5 * value).powf(0.77)
}

/// rayshade's wood: brown and green layers across x and y, grained
/// along z, as red, green and blue factors.
pub fn wood(p: DVec3) -> DVec3 {
    let chaos = noise::chaos(p, 7);
    let layer = (8.0 * chaos + 7.0 * p.x + 3.0 * p.y).sin().sin().abs();
    let perturb = (40.0 * chaos + 50.0 * p.z).sin().abs();
    let brown_perturb = 0.6 * perturb + 0.3;
    let green_perturb = 0.2 * perturb + 0.8;
    let grain_perturb = 0.15 * perturb + 0.85;
    let grain = 0.5 * layer.powf(0.3);
    let brown = (0.5 * (layer + 1.0)).powf(0.6) * brown_perturb;
    let green = (0.5 * (layer + 1.0)).powf(0.6) * green_perturb;
    DVec3::new(
        (0.5 * brown + 0.35 * green) * 2.0 * grain,
        grain * brown.max(green) * grain_perturb,
        (0.25 * brown + 0.35 * green) * 2.0 * grain,
    )
}

impl Wind {
    /// rayshade's `Windy`: the ripples' offset to the normal at `p`.
    pub fn ripple(&self, p: DVec3) -> DVec3 {
        let wind = if self.chaos_scale != 0.0 {
            self.chaos_scale * noise::chaos(p * self.wind_scale, 7)
        } else {
            1.0
        };
        let mut sum = self.bump_scale * noise::vector_noise(p);
        let mut frequency = 1.0;
        let mut amplitude = wind;
        for _ in 0..self.octaves {
            frequency *= self.tscale;
            sum += amplitude * noise::vector_noise(p * frequency);
            amplitude *= self.hscale;
        }
        sum * (wind + self.offset)
    }
}

fn bump(point: &mut ShadingPoint, offset: DVec3) {
    point.normal = (point.normal + offset)
        .try_normalize()
        .unwrap_or(point.normal);
}

fn blend_surface(into: &mut SurfaceAttributes, other: &SurfaceAttributes, t: f64) {
    into.ambient = into.ambient.lerp(other.ambient, t);
    into.diffuse = into.diffuse.lerp(other.diffuse, t);
    into.specular = into.specular.lerp(other.specular, t);
    into.specpow += (other.specpow - into.specpow) * t;
    into.reflect += (other.reflect - into.reflect) * t;
    into.transp += (other.transp - into.transp) * t;
}

/// rayshade's `MakeBump`: the normal tilted by `fu` along `n x dv` and by
/// `-fv` along `n x du`.
fn make_bump(point: &mut ShadingPoint, du: DVec3, dv: DVec3, fu: f64, fv: f64) {
    let n = point.normal;
    point.normal = (n + fu * n.cross(dv) - fv * n.cross(du))
        .try_normalize()
        .unwrap_or(n);
}

/// rayshade's stripe: a band `width` wide along both u = 0 and v = 0 of
/// every unit cell takes the stripe's surface; between it and the flat
/// middle of the cell, a bevel a band wide is bumped by `bump`, each of
/// its four sides (split by the cell's diagonals) outwards.
fn stripe(
    at: SurfaceCoordinates,
    surface: SurfaceAttributes,
    width: f64,
    bump: f64,
    point: &mut ShadingPoint,
) {
    let u = at.uv.x - at.uv.x.floor();
    let v = at.uv.y - at.uv.y.floor();
    if u > 2.0 * width && v > 2.0 * width && u <= 1.0 - width && v <= 1.0 - width {
        return;
    }
    if u < width || v < width {
        point.surface = surface;
        return;
    }
    let u = (u - width) / (1.0 - width);
    let v = (v - width) / (1.0 - width);
    let (fu, fv) = match (v < u, v < 1.0 - u) {
        (true, true) => (0.0, -bump),
        (true, false) => (bump, 0.0),
        (false, true) => (-bump, 0.0),
        (false, false) => (0.0, bump),
    };
    make_bump(point, at.du, at.dv, fu, fv);
}

/// (u, v) of a projection at `p` in the space the texture was attached
/// in, and the directions of u and v there, as rayshade's mappings give
/// them.
fn mapped_uv(mapping: &Mapping, p: DVec3) -> (DVec2, DVec3, DVec3) {
    use std::f64::consts::{PI, TAU};
    const EPSILON: f64 = 1e-5;
    let (center, up, u_axis) = match mapping.axes {
        Some([center, up, u_axis]) => (center, up, u_axis),
        None => (DVec3::ZERO, DVec3::Z, DVec3::X),
    };
    // The angle about the up axis, from u_axis, as a fraction of a turn.
    let turn = |x: f64, y: f64, r: f64| {
        let t = (x / r).clamp(-1.0, 1.0).acos() / TAU;
        if y < 0.0 {
            1.0 - t
        } else {
            t
        }
    };
    match mapping.kind {
        MappingKind::Planar => match mapping.axes {
            None => (
                DVec2::new(p.x - center.x, p.y - center.y),
                DVec3::X,
                DVec3::Y,
            ),
            Some(_) => {
                // The coordinates of p in the basis (U, V, U x V).
                let basis = DMat3::from_cols(u_axis, up, u_axis.cross(up));
                let q = basis.inverse() * (p - center);
                let q = if q.is_finite() { q } else { DVec3::ZERO };
                (
                    q.truncate(),
                    u_axis.normalize_or_zero(),
                    up.normalize_or_zero(),
                )
            }
        },
        MappingKind::Cylindrical | MappingKind::Spherical => {
            let norm = up.normalize_or_zero();
            let v_axis = norm.cross(u_axis).normalize_or_zero();
            let u_axis = v_axis.cross(norm).normalize_or_zero();
            let q = p - center;
            let (nx, ny) = (u_axis.dot(q), v_axis.dot(q));
            let du = norm.cross(p).normalize_or_zero();
            if mapping.kind == MappingKind::Cylindrical {
                let r = nx.hypot(ny);
                let u = if r < EPSILON { 0.0 } else { turn(nx, ny, r) };
                return (DVec2::new(u, norm.dot(q)), du, norm);
            }
            let Some(d) = q.try_normalize() else {
                return (DVec2::ZERO, du, norm);
            };
            let phi = (-norm.dot(d)).clamp(-1.0, 1.0).acos();
            let v = phi / PI;
            let u = if v < EPSILON || (v - 1.0).abs() < EPSILON {
                0.0
            } else {
                let t = u_axis.dot(d) / phi.sin();
                let t = if t > 1.0 {
                    0.0
                } else if t < -1.0 {
                    0.5
                } else {
                    t.acos() / TAU
                };
                if v_axis.dot(d) > 0.0 {
                    t
                } else {
                    1.0 - t
                }
            };
            (DVec2::new(u, v), du, norm)
        }
        MappingKind::Uv => (DVec2::ZERO, DVec3::X, DVec3::Y),
    }
}

/// rayshade's `TileValue`: whether an image tiled `tile` times leaves the
/// point at (u, v) untouched. 0 repeats for ever; a positive count keeps
/// the image to [0, count]; a negative one leaves out [0, -count].
fn outside_tiles(tile: [f64; 2], u: f64, v: f64) -> bool {
    const NONE: f64 = 0.001;
    let [tu, tv] = tile;
    if tu.abs() < NONE && tv.abs() < NONE {
        return false;
    }
    if tu < -NONE && tv < -NONE && (u > -tu || u < 0.0 || v > -tv || v < 0.0) {
        return false;
    }
    (tu > NONE && (u > tu || u < 0.0))
        || (tv > NONE && (v > tv || v < 0.0))
        || (tu < -NONE && u > 0.0 && u < -tu)
        || (tv < -NONE && v > 0.0 && v < -tv)
}

/// An image texture at `at`, as rayshade applies it: without a component
/// the image's colour scales the ambient, diffuse and specular colours
/// (of `textsurf` when there is one); a colour component scales that
/// colour by the image mapped into `range`; a number component by the
/// red channel so mapped; `bump` tilts the normal by the red channel's
/// change to the next texel across and up.
fn apply_image(
    image: &PlainImage,
    texture: &ImageTexture,
    textsurf: Option<&SurfaceAttributes>,
    at: SurfaceCoordinates,
    point: &mut ShadingPoint,
) {
    use raykit_scene::Component as C;
    let (u, v) = (at.uv.x, at.uv.y);
    if outside_tiles(texture.tile, u, v) {
        return;
    }
    let color = image.sample(u, v, texture.smooth);
    let ranged = |value: f64| texture.low + value * (texture.high - texture.low);
    if texture.components.is_empty() {
        let mut surface = textsurf.copied().unwrap_or(point.surface);
        surface.ambient *= color;
        surface.diffuse *= color;
        surface.specular *= color;
        point.surface = surface;
        return;
    }
    let ranged_color = DVec3::from_array(color.to_array().map(ranged));
    for component in &texture.components {
        let surface = &mut point.surface;
        match component {
            C::Ambient => surface.ambient *= ranged_color,
            C::Diffuse => surface.diffuse *= ranged_color,
            C::Body => surface.body *= ranged_color,
            C::Specular => surface.specular *= ranged_color,
            C::Reflect => surface.reflect *= ranged(color.x),
            C::Transp => surface.transp *= ranged(color.x),
            C::Specpow => surface.specpow *= ranged(color.x),
            C::Index => surface.index *= ranged(color.x),
            C::Bump => {
                let (w, h) = (image.width as f64, image.height as f64);
                let across = image.sample(u + 1.0 / w, v, texture.smooth).x - color.x;
                let up = image.sample(u, v + 1.0 / h, texture.smooth).x - color.x;
                make_bump(point, at.du, at.dv, ranged(across), ranged(up));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const POINT: DVec3 = DVec3::new(0.25, 0.5, 0.75);

    /// The default surface with diffuse 0.8 and specular 1.
    fn surface() -> SurfaceAttributes {
        let mut surface = crate::tests::scene("")
            .surface(raykit_scene::SurfaceId::DEFAULT)
            .attributes;
        surface.diffuse = DVec3::splat(0.8);
        surface.specular = DVec3::ONE;
        surface
    }

    /// `pattern` (in world space) applied at `world` on a surface facing
    /// up, for the ray from `origin`, as pixel sample `sample` of 4 x 4.
    fn apply_at(pattern: Pattern, world: DVec3, origin: DVec3, sample: u32) -> ShadingPoint {
        let texture = TextureUse {
            pattern,
            texture_from_world: DAffine3::IDENTITY,
            uv_space: Some(Box::new(UvSpace::new(
                DAffine3::IDENTITY,
                DAffine3::IDENTITY,
            ))),
        };
        let ray = Ray::new(origin, (world - origin).normalize());
        let mut rng = Rng::for_pixel(1, 2, 3);
        let mut hit = HitContext {
            ray: &ray,
            uv: DVec2::ZERO,
            u_direction: DVec3::X,
            sample,
            samples_per_side: 4,
            rng: &mut rng,
        };
        let mut point = ShadingPoint {
            surface: surface(),
            normal: DVec3::Z,
        };
        texture.apply(world, &mut hit, &mut point);
        point
    }

    #[test]
    fn solid_textures_have_rayshades_values_at_a_fixed_point() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(noise::noise(POINT), 0.16748028993606567));
        assert!(close(marble(POINT), 0.4230181424764018));
        let w = wood(POINT);
        assert!(close(w.x, 0.36547589440061345) && close(w.z, 0.29389427021176606));
        let omega = noise::fbm_omega(0.5, 2.0);
        assert!(close(noise::fbm(POINT, omega, 2.0, 6), 0.0850260853767395));
        let wind = Wind {
            scale: 1.0,
            wind_scale: 1.0,
            chaos_scale: 1.0,
            bump_scale: 1.0,
            octaves: 3,
            tscale: 2.0,
            hscale: 0.5,
            offset: 0.0,
        };
        assert!(close(wind.ripple(POINT).y, 0.014886085003159818));
        for i in 0..200 {
            let p = DVec3::new(i as f64 * 0.37, i as f64 * -0.11, i as f64 * 0.73);
            assert!((0.0..=1.0).contains(&marble(p)));
        }
    }

    #[test]
    fn fbm_below_its_threshold_is_the_offset() {
        let fbm = |threshold: f64| Pattern::Fbm {
            offset: 0.25,
            scale: 1.0,
            omega: 0.5,
            lambda: 2.0,
            octaves: 6,
            threshold,
            colormap: None,
        };
        let below = apply_at(fbm(10.0), POINT, DVec3::Z * 9.0, 0);
        assert!((below.surface.diffuse.x - 0.8 * 0.25).abs() < 1e-12);
        let above = apply_at(fbm(-10.0), POINT, DVec3::Z * 9.0, 0);
        let sample = noise::fbm(POINT, 0.5, 2.0, 6);
        assert!((above.surface.diffuse.x - 0.8 * (0.25 + sample + 10.0)).abs() < 1e-12);
    }

    #[test]
    fn gloss_tilts_only_the_normal_within_its_cone() {
        let gloss = |glossiness: f64, sample: u32| {
            let point = apply_at(
                Pattern::Gloss {
                    spread: 1.0 - glossiness,
                },
                DVec3::ZERO,
                DVec3::new(1.0, 0.0, 5.0),
                sample,
            );
            assert_eq!(point.surface, surface(), "gloss changes no colour");
            point.normal
        };
        assert_eq!(gloss(1.0, 5), DVec3::Z, "a glossiness of 1 is a mirror");
        // A spread of s tilts by at most s * sqrt(2) across the unit normal.
        let limit = (0.5 * 2f64.sqrt()).atan();
        let normals: Vec<DVec3> = (0..16).map(|sample| gloss(0.5, sample)).collect();
        for normal in &normals {
            assert!((normal.length() - 1.0).abs() < 1e-12);
            assert!(normal.angle_between(DVec3::Z) <= limit + 1e-12);
        }
        // The samples' strata spread the normals over the whole cone.
        let spread = |f: fn(&DVec3) -> f64| {
            let values: Vec<f64> = normals.iter().map(f).collect();
            values.iter().cloned().fold(f64::MIN, f64::max)
                - values.iter().cloned().fold(f64::MAX, f64::min)
        };
        assert!(spread(|n| n.x) > 0.5 && spread(|n| n.y) > 0.5);
        assert_eq!(gloss(0.5, 3), gloss(0.5, 3), "deterministic");
    }

    #[test]
    fn square_points_fall_in_their_samples_cells() {
        let mut rng = Rng::for_pixel(0, 0, 0);
        for sample in 0..16 {
            let p = square_point(sample, 4, &mut rng);
            let cell = ((p + DVec2::ONE) / 0.5).floor();
            assert_eq!(cell, DVec2::new((sample % 4) as f64, (sample / 4) as f64));
        }
    }

    #[test]
    fn sky_is_clear_below_lthresh_and_opaque_above_cthresh() {
        // A sample of 0 maps to one half.
        assert_eq!(sky(0.0, 0.5, 0.4, 0.2, 0.0), 1.0);
        assert_eq!(sky(0.0, 0.5, 0.9, 0.7, 0.0), 0.0);
        assert!((sky(0.0, 0.5, 0.6, 0.4, 0.0) - 0.5).abs() < 1e-12);
        assert!((sky(0.0, 0.5, 0.6, 0.4, 2.0) - 0.25).abs() < 1e-12);
        let clear = apply_at(
            Pattern::Sky {
                scale: 0.0,
                omega: 0.5,
                lambda: 2.0,
                octaves: 6,
                cthresh: 0.9,
                lthresh: 0.8,
            },
            POINT,
            DVec3::Z * 9.0,
            0,
        );
        assert_eq!(clear.surface.transp, 1.0);
        assert_eq!(clear.surface.diffuse, DVec3::ZERO);
    }

    #[test]
    fn clouds_thin_towards_the_limb_and_vanish_from_inside() {
        let origin = DVec3::new(0.0, -4.0, 0.0);
        assert!((limb(origin, DVec3::Y) - 1.0).abs() < 1e-12);
        let edge = (origin.length_squared() - 1.0).sqrt() / origin.length();
        let grazing = DVec3::new((1.0 - edge * edge).sqrt(), edge, 0.0);
        assert!(limb(origin, grazing).abs() < 1e-12);
        let cloud = Pattern::Cloud(Box::new(Cloud {
            scale: 0.5,
            omega: 0.5,
            lambda: 2.0,
            octaves: 4,
            cthresh: 0.3,
            range: 0.4,
            transcale: 0.5,
            maxval: -1.0,
            primitive_from_world: DAffine3::IDENTITY,
        }));
        let centre = apply_at(cloud.clone(), -DVec3::Y, origin, 0).surface.transp;
        let rim = apply_at(cloud.clone(), DVec3::new(0.99, -0.1, 0.0), origin, 0)
            .surface
            .transp;
        assert!(centre < rim, "{centre} {rim}");
        let inside = apply_at(cloud, DVec3::Y, DVec3::ZERO, 0).surface;
        assert_eq!((inside.transp, inside.diffuse), (1.0, DVec3::ZERO));
    }

    #[test]
    fn windy_without_chaos_or_octaves_is_a_scaled_bump() {
        let calm = Wind {
            scale: 1.0,
            wind_scale: 1.0,
            chaos_scale: 0.0,
            bump_scale: 0.5,
            octaves: 0,
            tscale: 2.0,
            hscale: 0.5,
            offset: 1.0,
        };
        assert_eq!(calm.ripple(POINT), 0.5 * noise::vector_noise(POINT) * 2.0);
        let still = Wind {
            scale: 0.0,
            chaos_scale: 1.0,
            octaves: 3,
            ..calm
        };
        let point = apply_at(Pattern::Windy(still), POINT, DVec3::Z * 9.0, 0);
        assert_eq!(point.normal, DVec3::Z, "a scale of 0 bends nothing");
    }

    #[test]
    fn mount_colours_by_height_and_slope() {
        let ramp: String = (0..256).map(|i| format!("{i} {i} {i}\n")).collect();
        let colormap = Arc::new(Colormap::parse(&ramp).unwrap());
        let mount = |slope: f64| Pattern::Mount {
            colormap: colormap.clone(),
            turbulence: 0.0,
            slope,
            normal_to_object: DMat3::IDENTITY,
        };
        let at = DVec3::new(0.3, 0.2, 0.5);
        let flat = apply_at(mount(0.0), at, DVec3::Z * 9.0, 0).surface;
        assert!((flat.diffuse.x - 0.8 * 128.0 / 255.0).abs() < 1e-12);
        assert!((flat.specular.x - 128.0 / 255.0).abs() < 1e-12);
        // On a flat top the slope term is 0.
        let sloped = apply_at(mount(0.3), at, DVec3::Z * 9.0, 0).surface;
        assert_eq!(sloped.diffuse, flat.diffuse);
    }

    /// `pattern` at `world` on the plane z = 0 seen from above.
    fn from_above(pattern: Pattern, x: f64, y: f64) -> ShadingPoint {
        apply_at(pattern, DVec3::new(x, y, 0.0), DVec3::new(x, y, 9.0), 0)
    }

    fn planar_stripe(width: f64, bump: f64) -> Pattern {
        let mut stripe_surface = surface();
        stripe_surface.diffuse = DVec3::Y;
        Pattern::Stripe {
            surface: stripe_surface,
            width,
            bump,
            mapping: Mapping {
                kind: MappingKind::Planar,
                axes: None,
            },
        }
    }

    #[test]
    fn stripes_run_along_u_and_v_with_a_bevel_inside_each_cell() {
        let stripe = |x, y| from_above(planar_stripe(0.1, 1.0), x, y);
        // Bands along both u = 0 and v = 0 take the stripe's surface, flat.
        for (x, y) in [(0.05, 0.5), (0.5, 0.05), (3.05, -0.95)] {
            let point = stripe(x, y);
            assert_eq!(point.surface.diffuse, DVec3::Y, "({x}, {y})");
            assert_eq!(point.normal, DVec3::Z);
        }
        // The middle of a cell is left as it is.
        let middle = stripe(0.5, 0.5);
        assert_eq!(middle.surface.diffuse, DVec3::splat(0.8));
        assert_eq!(middle.normal, DVec3::Z);
        // The bevel between: each side, split by the cell's diagonals,
        // tilted by rayshade's MakeBump, n + fu (n x dv) - fv (n x du),
        // with du = x and dv = y on this plane.
        let n = std::f64::consts::FRAC_1_SQRT_2;
        let sides = [
            ((0.15, 0.5), DVec3::new(n, 0.0, n)),  // left: fu = -1
            ((0.95, 0.5), DVec3::new(-n, 0.0, n)), // right: fu = 1
            ((0.5, 0.15), DVec3::new(0.0, n, n)),  // bottom: fv = -1
            ((0.5, 0.95), DVec3::new(0.0, -n, n)), // top: fv = 1
        ];
        for ((x, y), expected) in sides {
            let point = stripe(x, y);
            assert_eq!(point.surface.diffuse, DVec3::splat(0.8), "({x}, {y})");
            assert!(
                (point.normal - expected).length() < 1e-12,
                "({x}, {y}): {}",
                point.normal
            );
        }
    }

    #[test]
    fn checker_cells_count_zero_as_one_as_rayshade_does() {
        assert!(!checker_cell_is_odd(DVec3::splat(0.5)));
        assert!(checker_cell_is_odd(DVec3::new(0.0, 0.5, 0.5)));
        assert!(!checker_cell_is_odd(DVec3::new(1e-300, 0.5, 0.5)));
        assert!(checker_cell_is_odd(DVec3::new(-0.5, 0.5, 0.5)));
        assert!(!checker_cell_is_odd(DVec3::new(-1.0, 0.5, 0.5)));
        assert!(!checker_cell_is_odd(DVec3::new(1.5, 2.5, 3.5)));
        assert!(checker_cell_is_odd(DVec3::new(1.5, 2.5, 4.5)));
    }

    #[test]
    fn fbmbump_adds_its_offset_to_each_component_and_leaves_the_normal_long() {
        let fbmbump = |offset, scale| Pattern::FbmBump {
            offset,
            scale,
            omega: noise::fbm_omega(0.5, 2.0),
            lambda: 2.0,
            octaves: 3,
        };
        let flat = apply_at(fbmbump(0.3, 0.0), POINT, POINT + DVec3::Z, 0);
        assert_eq!(flat.normal, DVec3::new(0.3, 0.3, 1.3));
        let displacement = noise::vector_fbm(POINT, noise::fbm_omega(0.5, 2.0), 2.0, 3);
        let bumped = apply_at(fbmbump(0.3, 2.0), POINT, POINT + DVec3::Z, 0);
        assert_eq!(
            bumped.normal,
            DVec3::Z + DVec3::splat(0.3) + displacement * 2.0
        );
    }

    #[test]
    fn images_tile_as_rayshades_tile_value_says() {
        // 0 repeats everywhere; a positive count keeps to [0, count].
        assert!(!outside_tiles([0.0, 0.0], 7.5, -3.0));
        assert!(!outside_tiles([2.0, 1.0], 1.5, 0.5));
        assert!(outside_tiles([2.0, 1.0], 2.5, 0.5));
        assert!(outside_tiles([2.0, 1.0], 1.5, -0.5));
        assert!(!outside_tiles([0.0, 1.0], -9.0, 0.5));
        // Negative counts leave [0, -count] out, unless both are negative
        // and the point is outside that square.
        assert!(outside_tiles([-1.0, 0.0], 0.5, 7.0));
        assert!(!outside_tiles([-1.0, 0.0], 1.5, 7.0));
        assert!(!outside_tiles([-1.0, -1.0], 1.5, 0.5));
        assert!(outside_tiles([-1.0, -1.0], 0.5, 0.5));
    }

    /// A 2 x 2 image: its first row red, green; its second blue, white.
    fn image_pattern(components: Vec<raykit_scene::Component>, textsurf: bool) -> Pattern {
        let mut textured = surface();
        textured.diffuse = DVec3::splat(0.5);
        textured.body = DVec3::splat(0.25);
        Pattern::Image {
            image: Arc::new(
                PlainImage::parse(b"2 2\n\xff\x00\x00\x00\xff\x00\x00\x00\xff\xff\xff\xff")
                    .unwrap(),
            ),
            texture: Box::new(ImageTexture {
                file: "card".into(),
                components,
                high: 1.0,
                low: 0.5,
                smooth: false,
                textsurf: None,
                tile: [0.0, 0.0],
                mapping: Mapping {
                    kind: MappingKind::Planar,
                    axes: None,
                },
            }),
            textsurf: textsurf.then_some(textured),
        }
    }

    #[test]
    fn an_image_colours_the_surface_as_rayshade_does() {
        use raykit_scene::Component as C;
        // No component: ambient, diffuse and specular scaled by the raw
        // colour, of textsurf when there is one; the body is left alone.
        let plain = from_above(image_pattern(vec![], true), 0.25, 0.75);
        assert_eq!(plain.surface.diffuse, DVec3::new(0.0, 0.0, 0.5));
        assert_eq!(plain.surface.specular, DVec3::Z);
        assert_eq!(plain.surface.body, DVec3::splat(0.25));
        let own = from_above(image_pattern(vec![], false), 0.75, 0.25);
        assert_eq!(own.surface.diffuse, DVec3::new(0.0, 0.8, 0.0));
        // A component: the colour mapped into the range (here 0.5..1);
        // textsurf counts only without one.
        let diffuse = from_above(image_pattern(vec![C::Diffuse], true), 0.25, 0.25);
        assert_eq!(diffuse.surface.diffuse, DVec3::new(0.8, 0.4, 0.4));
        let reflect = from_above(image_pattern(vec![C::Specpow], false), 0.75, 0.25);
        assert_eq!(reflect.surface.specpow, surface().specpow * 0.5);
    }

    #[test]
    fn an_image_bump_tilts_by_the_red_channels_change_to_the_next_texel() {
        use raykit_scene::Component as C;
        // At the red texel, red falls by 1 to the next across and to the
        // next up; mapped into 0.5..1 each change is 0. At the green texel
        // it rises by 1 across (wrapping to red) and up (white): 1 and 1.
        let still = from_above(image_pattern(vec![C::Bump], false), 0.25, 0.25);
        assert_eq!(still.normal, DVec3::Z);
        let tilted = from_above(image_pattern(vec![C::Bump], false), 0.75, 0.25);
        // n + fu (n x dv) - fv (n x du) with fu = fv = 1.
        let expected = DVec3::new(-1.0, -1.0, 1.0).normalize();
        assert!(
            (tilted.normal - expected).length() < 1e-12,
            "{}",
            tilted.normal
        );
    }
}
