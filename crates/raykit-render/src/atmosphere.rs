//! The atmosphere's effects (Guide, section 6.2): `fog`, `mist` and
//! `fogdeck` blend their colour into rays that travel outside every
//! object, by rayshade 4.0's formulas. rayshade keeps an `atmosphere`'s
//! effects in a list built by prepending, so the last written is applied
//! first; a ray that meets nothing has travelled `FAR_AWAY`.

use glam::DVec3;
use raykit_scene::{EffectKind, Scene};

use crate::noise;
use crate::ray::Ray;

/// How far a ray that hits nothing has gone (rayshade's FAR_AWAY).
pub const FAR_AWAY: f64 = 1e14;
/// Below this a height difference, a thinness or a density is none
/// (rayshade's EPSILON).
const NEGLIGIBLE: f64 = 1e-5;

/// The scene's effects in the order they are applied.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Atmosphere {
    effects: Vec<EffectKind>,
    /// rayshade 4.0 tests a ray's slope against the fog deck with C's
    /// integer `abs`, which truncates every slope but a vertical one to 0:
    /// drawn as the program draws it, only vertical rays are fogged.
    fogdeck_truncates_slope: bool,
}

impl Atmosphere {
    pub fn from_scene(scene: &Scene) -> Atmosphere {
        let effects = scene
            .atmosphere
            .effects
            .iter()
            .rev()
            .map(|e| e.kind)
            .collect();
        Atmosphere {
            effects,
            fogdeck_truncates_slope: scene.defaults().fogdeck_truncates_slope,
        }
    }

    /// `color` as seen through the air along `ray` (unit direction) from
    /// `distance` away.
    pub fn apply(&self, ray: &Ray, distance: f64, mut color: DVec3) -> DVec3 {
        for effect in &self.effects {
            color = match *effect {
                EffectKind::Fog {
                    color: fog,
                    thinness,
                } => blend(color, fog, distance, thinness),
                EffectKind::Mist {
                    color: mist,
                    thinness,
                    zero,
                    scale,
                } => {
                    let density = mist_density(ray, distance, zero, 1.0 / scale);
                    blend(color, mist, distance * density, thinness)
                }
                EffectKind::Fogdeck {
                    altitude,
                    offset,
                    scale,
                    chaos_scale,
                    octaves,
                    color: fog,
                    thinness,
                } => {
                    // The fog lies beyond where the ray crosses the deck's
                    // plane, thicker where the chaos there is.
                    let slope = if self.fogdeck_truncates_slope {
                        ray.direction.z.trunc()
                    } else {
                        ray.direction.z
                    };
                    if slope.abs() < NEGLIGIBLE {
                        continue;
                    }
                    let crossing = (altitude - ray.origin.z) / ray.direction.z;
                    if !(NEGLIGIBLE..=distance).contains(&crossing) {
                        continue;
                    }
                    let at = ray.at(crossing) * scale;
                    let density =
                        offset + chaos_scale * noise::absolute_chaos(at, octaves.clamp(0, 32));
                    let thinness = if density < NEGLIGIBLE {
                        thinness * f64::MAX
                    } else {
                        thinness / density
                    };
                    blend(color, fog, distance - crossing, thinness)
                }
            };
        }
        color
    }
}

/// The mean density of mist along `ray` up to `distance`: it falls
/// exponentially with height above `zero`, scaled by `inverse_scale`.
pub fn mist_density(ray: &Ray, distance: f64, zero: f64, inverse_scale: f64) -> f64 {
    let end = ray.at(distance).z;
    let start = ray.origin.z;
    let rise = inverse_scale * (end - start);
    let at = |z: f64| (zero - z * inverse_scale).exp();
    if rise.abs() > NEGLIGIBLE {
        (at(start) - at(end)) / rise
    } else {
        at(end)
    }
}

/// Per channel, `color` with `into` blended in as after `distance` of a
/// medium that lets half through every `thinness`.
fn blend(color: DVec3, into: DVec3, distance: f64, thinness: DVec3) -> DVec3 {
    let keep = DVec3::new(
        attenuation(distance, thinness.x),
        attenuation(distance, thinness.y),
        attenuation(distance, thinness.z),
    );
    color * keep + into * (DVec3::ONE - keep)
}

/// The fraction of light kept over `distance` where half is kept every
/// `thinness` (rayshade's `ExpAtten`: nothing below e^-10); a distance that
/// is not a number keeps everything.
pub fn attenuation(distance: f64, thinness: f64) -> f64 {
    if distance.is_nan() {
        return 1.0;
    }
    if thinness < NEGLIGIBLE {
        return 0.0;
    }
    let exponent = -std::f64::consts::LN_2 * distance / thinness;
    if exponent < -10.0 || exponent.is_nan() {
        0.0
    } else {
        exponent.exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(origin: [f64; 3], direction: [f64; 3]) -> Ray {
        Ray::new(DVec3::from(origin), DVec3::from(direction).normalize())
    }

    #[test]
    fn attenuation_halves_every_thinness_and_stops_at_e_minus_10() {
        assert_eq!(attenuation(0.0, 2.0), 1.0);
        assert!((attenuation(2.0, 2.0) - 0.5).abs() < 1e-12);
        assert!((attenuation(4.0, 2.0) - 0.25).abs() < 1e-12);
        assert_eq!(attenuation(29.0, 2.0), 0.0);
        assert_eq!(attenuation(1.0, 0.0), 0.0);
        assert_eq!(attenuation(f64::INFINITY, 1.0), 0.0);
        assert_eq!(attenuation(f64::NAN, 1.0), 1.0);
    }

    #[test]
    fn fog_blends_by_distance_and_covers_the_background() {
        let fog = Atmosphere {
            effects: vec![EffectKind::Fog {
                color: DVec3::ONE,
                thinness: DVec3::splat(10.0),
            }],
            fogdeck_truncates_slope: false,
        };
        let r = ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let half = fog.apply(&r, 10.0, DVec3::ZERO);
        assert!((half - DVec3::splat(0.5)).length() < 1e-9, "{half}");
        assert_eq!(fog.apply(&r, FAR_AWAY, DVec3::ZERO), DVec3::ONE);
    }

    #[test]
    fn mist_grows_with_distance_and_falls_with_height() {
        let mist = |origin: [f64; 3], direction: [f64; 3], distance: f64| {
            let r = ray(origin, direction);
            let atmosphere = Atmosphere {
                effects: vec![EffectKind::Mist {
                    color: DVec3::ONE,
                    thinness: DVec3::splat(20.0),
                    zero: 0.0,
                    scale: 1.0,
                }],
                fogdeck_truncates_slope: false,
            };
            atmosphere.apply(&r, distance, DVec3::ZERO).x
        };
        let level = [0.0, 1.0, 0.0];
        // More mist the farther a level ray goes...
        assert!(mist([0.0, 0.0, 0.5], level, 10.0) < mist([0.0, 0.0, 0.5], level, 20.0));
        // ...and less the higher it runs.
        assert!(mist([0.0, 0.0, 2.0], level, 10.0) < mist([0.0, 0.0, 0.5], level, 10.0));
        // A rising ray sees less than a level one from the same point.
        let rising = [0.0, 1.0, 0.5];
        assert!(mist([0.0, 0.0, 0.5], rising, 10.0) < mist([0.0, 0.0, 0.5], level, 10.0));
        // The mean density of a sloping ray is that of the exponential
        // integrated along it.
        let r = ray([0.0, 0.0, 0.0], [0.0, 3.0, 4.0]);
        let expected = (1.0 - (-4.0f64).exp()) / 4.0;
        assert!((mist_density(&r, 5.0, 0.0, 1.0) - expected).abs() < 1e-12);
    }

    fn deck(fogdeck_truncates_slope: bool) -> Atmosphere {
        Atmosphere {
            effects: vec![EffectKind::Fogdeck {
                altitude: 1.0,
                offset: 1.0,
                scale: DVec3::ONE,
                chaos_scale: 0.0,
                octaves: 4,
                color: DVec3::ONE,
                thinness: DVec3::splat(2.0),
            }],
            fogdeck_truncates_slope,
        }
    }

    #[test]
    fn fogdeck_fogs_only_beyond_the_deck() {
        for truncated in [false, true] {
            let deck = deck(truncated);
            let down = ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]);
            // Above the deck nothing; 2 below it, half.
            assert_eq!(deck.apply(&down, 3.0, DVec3::ZERO), DVec3::ZERO);
            let below = deck.apply(&down, 6.0, DVec3::ZERO);
            assert!((below - DVec3::splat(0.5)).length() < 1e-9, "{below}");
            let level = ray([0.0, 0.0, 5.0], [1.0, 0.0, 0.0]);
            assert_eq!(deck.apply(&level, FAR_AWAY, DVec3::ZERO), DVec3::ZERO);
        }
    }

    #[test]
    fn the_programs_fogdeck_fogs_only_vertical_rays() {
        // A steep ray that is not vertical: fogged as meant, not by the
        // program, whose integer abs makes its slope 0.
        let steep = ray([0.0, 0.0, 5.0], [0.1, 0.0, -1.0]);
        assert_ne!(deck(false).apply(&steep, 8.0, DVec3::ZERO), DVec3::ZERO);
        assert_eq!(deck(true).apply(&steep, 8.0, DVec3::ZERO), DVec3::ZERO);
        // The scene's convention picks which: the program's by default.
        let program = crate::tests::scene("atmosphere fogdeck 1 1 1 1 1 0 4 1 1 1 2 2 2");
        assert!(Atmosphere::from_scene(&program).fogdeck_truncates_slope);
    }

    #[test]
    fn the_last_effect_written_is_applied_first() {
        let scene = crate::tests::scene("atmosphere fog 1 0 0 1 1 1 fog 0 0 1 1 1 1");
        let atmosphere = Atmosphere::from_scene(&scene);
        let r = ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        // The blue fog first, then the red over it: red wins.
        let seen = atmosphere.apply(&r, FAR_AWAY, DVec3::ZERO);
        assert_eq!(seen, DVec3::X);
    }
}
