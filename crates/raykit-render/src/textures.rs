//! Textures (Guide, chapter 8): each changes the surface at a point, or
//! bends the normal, in its own space.
//!
//! The noise is Perlin's gradient noise with a fixed permutation, so every
//! texture is a deterministic function of the point; fBm, turbulence and
//! the patterns built on them follow rayshade's definitions in shape
//! (octaves, H, lambda) though not bit for bit.

use std::sync::Arc;

use glam::{DAffine3, DVec2, DVec3};
use raykit_diagnostics::Diagnostic;
use raykit_scene::textures::{ImageTexture, Mapping};
use raykit_scene::{Scene, SurfaceAttributes, Texture, TextureKind};

use crate::files::{Colormap, PlainImage};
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
        h: f64,
        lambda: f64,
        octaves: i32,
        threshold: f64,
        colormap: Option<Arc<Colormap>>,
    },
    FbmBump {
        offset: f64,
        scale: f64,
        h: f64,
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
}

/// A texture as placed: its pattern and the matrix from the world into
/// its space.
#[derive(Clone, Debug)]
pub struct TextureUse {
    pub pattern: Pattern,
    pub texture_from_world: DAffine3,
}

/// The surface and normal at a point, as textures change them.
pub struct ShadingPoint {
    pub surface: SurfaceAttributes,
    pub normal: DVec3,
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
    let colormap = |name: &Option<Box<str>>| -> Result<Option<Arc<Colormap>>, Box<Diagnostic>> {
        name.as_ref()
            .map(|name| resources.colormap(name, texture.span))
            .transpose()
    };
    let pattern = match &texture.kind {
        TextureKind::Checker { surface: id } => Pattern::Checker(surface(*id)),
        TextureKind::Bump { scale } => Pattern::Bump(*scale),
        TextureKind::Marble { colormap: name } => Pattern::Marble(colormap(name)?),
        TextureKind::Wood => Pattern::Wood,
        TextureKind::Fbm {
            offset,
            scale,
            h,
            lambda,
            octaves,
            threshold,
            colormap: name,
        } => Pattern::Fbm {
            offset: *offset,
            scale: *scale,
            h: *h,
            lambda: *lambda,
            octaves: (*octaves).clamp(0, 32),
            threshold: *threshold,
            colormap: colormap(name)?,
        },
        TextureKind::FbmBump {
            offset,
            scale,
            h,
            lambda,
            octaves,
        } => Pattern::FbmBump {
            offset: *offset,
            scale: *scale,
            h: *h,
            lambda: *lambda,
            octaves: (*octaves).clamp(0, 32),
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
        other => {
            let name = match other {
                TextureKind::Gloss { .. } => "gloss",
                TextureKind::Cloud { .. } => "cloud",
                TextureKind::Sky { .. } => "sky",
                TextureKind::Windy { .. } => "windy",
                _ => "mount",
            };
            return Err(Box::new(
                Diagnostic::warning(
                    "not-drawn",
                    texture.keyword,
                    format!("raykit's renderer does not draw the `{name}` texture yet"),
                )
                .with_note("the object is drawn without it"),
            ));
        }
    };
    let world_from_texture = match &texture.transform {
        Some(transform) => world_from_object * transform.matrix,
        None => world_from_object,
    };
    Ok(TextureUse {
        pattern,
        texture_from_world: world_from_texture.inverse(),
    })
}

impl TextureUse {
    /// Changes `point` for a hit at `world` with surface coordinates `uv`.
    pub fn apply(&self, world: DVec3, uv: DVec2, point: &mut ShadingPoint) {
        let p = self.texture_from_world.transform_point3(world);
        match &self.pattern {
            Pattern::Checker(surface) => {
                let parity = p.x.floor() + p.y.floor() + p.z.floor();
                if parity.rem_euclid(2.0) >= 1.0 {
                    point.surface = *surface;
                }
            }
            Pattern::Bump(scale) => bump(point, *scale * noise_gradient(p)),
            Pattern::Marble(colormap) => {
                let value = marble(p);
                match colormap {
                    Some(map) => {
                        let color = map.lookup(value);
                        point.surface.diffuse *= color;
                        point.surface.ambient *= color;
                    }
                    None => {
                        point.surface.diffuse *= value;
                        point.surface.ambient *= value;
                    }
                }
            }
            Pattern::Wood => {
                let color = wood(p);
                point.surface.diffuse *= color;
                point.surface.ambient *= color;
            }
            Pattern::Fbm {
                offset,
                scale,
                h,
                lambda,
                octaves,
                threshold,
                colormap,
            } => {
                let mut value = offset + scale * fbm(p, *h, *lambda, *octaves);
                if value < *threshold {
                    value = 0.0;
                }
                let color = match colormap {
                    Some(map) => map.lookup(value),
                    None => DVec3::splat(value),
                };
                point.surface.diffuse *= color;
                point.surface.ambient *= color;
            }
            Pattern::FbmBump {
                offset,
                scale,
                h,
                lambda,
                octaves,
            } => {
                let gradient = fbm_gradient(p, *h, *lambda, *octaves);
                bump(point, (offset + scale) * gradient);
            }
            Pattern::Blotch { blend, surface } => {
                let value = noise(p) * 0.5 + 0.5;
                if value > *blend {
                    let t = ((value - blend) / (1.0 - blend).max(1e-9)).clamp(0.0, 1.0);
                    blend_surface(&mut point.surface, surface, t);
                }
            }
            Pattern::Stripe {
                surface,
                width,
                bump: amount,
                mapping,
            } => {
                let (u, _) = map_uv(mapping, p, uv);
                let u = u.rem_euclid(1.0);
                if u < *width {
                    point.surface = *surface;
                    // The stripe's edges are bumped across u.
                    let edge = (u / width.max(1e-9) * std::f64::consts::PI).cos();
                    bump(point, DVec3::splat(amount * edge * 0.1));
                }
            }
            Pattern::Image {
                image,
                texture,
                textsurf,
            } => {
                let (u, v) = map_uv(&texture.mapping, p, uv);
                if let Some(surface) = textsurf {
                    point.surface = *surface;
                }
                apply_image(image, texture, u, v, point);
            }
        }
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

/// The u, v of a mapping; for `uv`, the primitive's own coordinates.
fn map_uv(mapping: &Mapping, p: DVec3, uv: DVec2) -> (f64, f64) {
    use raykit_parser::ast::MappingKind as M;
    let (origin, up, across) = match mapping.axes {
        Some([origin, up, across]) => (origin, up, across),
        None => (DVec3::ZERO, DVec3::Z, DVec3::X),
    };
    let q = p - origin;
    let third = up.cross(across);
    match mapping.kind {
        M::Uv => (uv.x, uv.y),
        M::Planar => (q.dot(across), q.dot(up)),
        M::Cylindrical => {
            let angle = q.dot(third).atan2(q.dot(across));
            (angle / std::f64::consts::TAU + 0.5, q.dot(up))
        }
        M::Spherical => {
            let angle = q.dot(third).atan2(q.dot(across));
            let r = q.length().max(1e-12);
            let polar = (q.dot(up) / r).clamp(-1.0, 1.0).acos();
            (
                angle / std::f64::consts::TAU + 0.5,
                1.0 - polar / std::f64::consts::PI,
            )
        }
    }
}

fn apply_image(
    image: &PlainImage,
    texture: &ImageTexture,
    u: f64,
    v: f64,
    point: &mut ShadingPoint,
) {
    use raykit_parser::ast::Component as C;
    let [tile_u, tile_v] = texture.tile;
    // Outside the tiles nothing changes.
    if (tile_u > 0.0 && (u < 0.0 || u > tile_u)) || (tile_v > 0.0 && (v < 0.0 || v > tile_v)) {
        return;
    }
    let color = image.sample(u.rem_euclid(1.0), v.rem_euclid(1.0), texture.smooth);
    let scalar = color.dot(DVec3::splat(1.0 / 3.0));
    let ranged = texture.low + (texture.high - texture.low) * scalar;
    if texture.components.is_empty() {
        point.surface.diffuse *= color;
        point.surface.ambient *= color;
        return;
    }
    for component in &texture.components {
        match component {
            C::Ambient => point.surface.ambient *= color,
            C::Diffuse => point.surface.diffuse *= color,
            C::Body => point.surface.body *= color,
            C::Specular => point.surface.specular *= color,
            C::Reflect => point.surface.reflect *= ranged,
            C::Transp => point.surface.transp *= ranged,
            C::Specpow => point.surface.specpow *= ranged,
            C::Index => point.surface.index *= ranged,
            C::Bump => bump(point, DVec3::splat(ranged * 0.1)),
        }
    }
}

// ---- noise ----

/// Ken Perlin's reference permutation.
const PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

fn hash(i: i64) -> usize {
    PERMUTATION[(i & 255) as usize] as usize
}

fn gradient(h: usize, x: f64, y: f64, z: f64) -> f64 {
    let h = h & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// Perlin's improved noise, in about [-1, 1]; 0 at integer points.
pub fn noise(p: DVec3) -> f64 {
    if !p.is_finite() {
        return 0.0;
    }
    // Far from the origin f64 keeps too few fractional bits; wrap into the
    // permutation's period first.
    let p = DVec3::new(
        p.x.rem_euclid(256.0),
        p.y.rem_euclid(256.0),
        p.z.rem_euclid(256.0),
    );
    let cell = p.floor();
    let (xi, yi, zi) = (cell.x as i64, cell.y as i64, cell.z as i64);
    let f = p - cell;
    let fade = |t: f64| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let (u, v, w) = (fade(f.x), fade(f.y), fade(f.z));
    let a = hash(xi) + yi as usize;
    let aa = hash(a as i64) + zi as usize;
    let ab = hash(a as i64 + 1) + zi as usize;
    let b = hash(xi + 1) + yi as usize;
    let ba = hash(b as i64) + zi as usize;
    let bb = hash(b as i64 + 1) + zi as usize;
    let lerp = |t: f64, a: f64, b: f64| a + t * (b - a);
    let (x, y, z) = (f.x, f.y, f.z);
    lerp(
        w,
        lerp(
            v,
            lerp(
                u,
                gradient(hash(aa as i64), x, y, z),
                gradient(hash(ba as i64), x - 1.0, y, z),
            ),
            lerp(
                u,
                gradient(hash(ab as i64), x, y - 1.0, z),
                gradient(hash(bb as i64), x - 1.0, y - 1.0, z),
            ),
        ),
        lerp(
            v,
            lerp(
                u,
                gradient(hash(aa as i64 + 1), x, y, z - 1.0),
                gradient(hash(ba as i64 + 1), x - 1.0, y, z - 1.0),
            ),
            lerp(
                u,
                gradient(hash(ab as i64 + 1), x, y - 1.0, z - 1.0),
                gradient(hash(bb as i64 + 1), x - 1.0, y - 1.0, z - 1.0),
            ),
        ),
    )
}

/// A vector of three decorrelated noises: rayshade's DNoise, which bumps
/// normals.
pub fn noise_gradient(p: DVec3) -> DVec3 {
    DVec3::new(
        noise(p),
        noise(p + DVec3::new(31.416, 47.853, 12.793)),
        noise(p + DVec3::new(-17.231, 5.117, 63.437)),
    )
}

/// Fractional Brownian motion: octaves of noise, each `lambda` times the
/// frequency and `lambda^-h` times the amplitude of the one before.
pub fn fbm(p: DVec3, h: f64, lambda: f64, octaves: i32) -> f64 {
    let mut value = 0.0;
    let mut frequency = 1.0;
    let amplitude_step = lambda.powf(-h);
    let mut amplitude = 1.0;
    for _ in 0..octaves {
        value += amplitude * noise(p * frequency);
        frequency *= lambda;
        amplitude *= amplitude_step;
    }
    value
}

fn fbm_gradient(p: DVec3, h: f64, lambda: f64, octaves: i32) -> DVec3 {
    let mut value = DVec3::ZERO;
    let mut frequency = 1.0;
    let amplitude_step = lambda.powf(-h);
    let mut amplitude = 1.0;
    for _ in 0..octaves {
        value += amplitude * noise_gradient(p * frequency);
        frequency *= lambda;
        amplitude *= amplitude_step;
    }
    value
}

/// Sum of |noise| over octaves: Perlin's turbulence.
pub fn turbulence(p: DVec3, octaves: i32) -> f64 {
    let mut value = 0.0;
    let mut scale = 1.0;
    for _ in 0..octaves {
        value += noise(p * scale).abs() / scale;
        scale *= 2.0;
    }
    value
}

/// Veins along x disturbed by turbulence, in [0, 1].
pub fn marble(p: DVec3) -> f64 {
    let value = (p.x + 4.0 * turbulence(p, 6)).sin();
    (value * 0.5 + 0.5).clamp(0.0, 1.0)
}

/// Rings about the z axis disturbed by noise, as light and dark wood.
pub fn wood(p: DVec3) -> DVec3 {
    let radius = (p.x * p.x + p.y * p.y).sqrt() + 0.3 * noise(p * 2.0);
    let ring = (radius * 8.0).fract();
    let light = DVec3::new(0.9, 0.62, 0.35);
    let dark = DVec3::new(0.5, 0.3, 0.12);
    light.lerp(dark, (ring * std::f64::consts::PI).sin().powi(4))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_zero_at_lattice_points_and_bounded() {
        assert_eq!(noise(DVec3::new(1.0, 2.0, 3.0)), 0.0);
        for i in 0..200 {
            let p = DVec3::new(i as f64 * 0.37, i as f64 * 0.11 - 3.0, i as f64 * 0.73);
            assert!(noise(p).abs() <= 1.1, "{}", noise(p));
        }
        assert_eq!(noise(DVec3::splat(f64::NAN)), 0.0);
    }

    #[test]
    fn textures_are_deterministic_at_fixed_points() {
        let p = DVec3::new(0.25, 0.5, 0.75);
        assert_eq!(noise(p), noise(p));
        assert!((marble(p) - marble(p)).abs() == 0.0);
        assert!((0.0..=1.0).contains(&marble(p)));
        let w = wood(p);
        assert!(w.x > w.z, "wood is brown: {w}");
        assert_eq!(fbm(p, 0.5, 2.0, 0), 0.0);
        assert_eq!(fbm(p, 0.5, 2.0, 1), noise(p));
    }
}
