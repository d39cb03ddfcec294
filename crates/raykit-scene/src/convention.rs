//! Defaults, and the two sources that disagree about them.
//!
//! The User's Guide and the rayshade 4.0 program do not always agree.
//! raykit follows the program ([`Convention::Rayshade4`], the default):
//! every scene was tuned by looking at what the program drew, so a preview
//! that followed the Guide would show a picture nobody meant. The Guide's
//! values ([`Convention::Guide`]) are kept beside them, for the linter and
//! the hovers to say where the two differ and for users who want the
//! documented behaviour. Where the Guide gives no value the program's is
//! used in both. The differences:
//!
//! | what | Guide | rayshade 4.0 program |
//! | --- | --- | --- |
//! | eye position | (0, -8, 0) | (0, -10, 0) |
//! | vfov from hfov | square pixels: 2·atan(tan(hfov/2)·yres/xres) | hfov·yres/xres |
//! | maxdepth | 15 (running.tex) | 5 |
//! | contrast | 0.25 0.2 0.4 | 0.2 0.15 0.3 |
//! | spot without angles | both angles 180° | both 0°, which lights only the axis |
//! | unset surface components | all zero, index = the atmosphere's | body 1 1 1, specpow 15, extinct 1, translucent specpow 15, index 1 |
//! | `atmosphere N` | N as written | N truncated to an integer |
//! | `fogdeck` | fog beyond where a ray crosses the deck | tests the ray's slope with C's integer `abs`, so only vertical rays get fog |
//!
//! Values both agree on: look point (0, 0, 0), up (0, 0, 1), hfov 45,
//! screen 512 x 512, aperture 0, focal distance |eyep - lookp|, no eye
//! separation (stereo needs one), cutoff 0.002, 3x3 jittered samples, box
//! filter of width 1 (gauss: 1.8), black background, report every 10
//! lines, one frame, start time 0, shutter 0, frame length 1, ambient light
//! 1 1 1, atmosphere index 1, and when no light is defined one directional
//! light of intensity 1 towards (1, -1, 1). The default surface ("white
//! plastic" in the Guide, values from the program): ambient 0.1, diffuse
//! 0.6, specular 0.5, specpow 12, body 1, extinct 1, index 1.

use glam::DVec3;

use crate::surfaces::SurfaceAttributes;

/// Which source to follow where the Guide and the program disagree.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default)]
pub enum Convention {
    /// The User's Guide, as documented.
    Guide,
    /// The rayshade 4.0 program, whose pictures every scene was tuned by.
    #[default]
    Rayshade4,
}

/// How the vertical field of view is derived when only hfov is given.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum VfovRule {
    /// 2·atan(tan(hfov/2)·yres/xres): pixels cover square areas.
    SquarePixels,
    /// hfov·yres/xres, rayshade 4.0's approximation.
    Linear,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Defaults {
    pub eye: DVec3,
    pub look: DVec3,
    pub up: DVec3,
    pub hfov: f64,
    pub vfov_rule: VfovRule,
    pub screen: [i32; 2],
    pub aperture: f64,
    pub max_depth: i32,
    pub cutoff: DVec3,
    pub samples: i32,
    pub jitter: bool,
    pub contrast: DVec3,
    pub background: DVec3,
    pub box_filter_width: f64,
    pub gauss_filter_width: f64,
    pub report_lines: i32,
    pub crop: [f64; 4],
    pub frames: i32,
    pub start_time: f64,
    pub shutter: f64,
    pub frame_length: f64,
    pub ambient_light: DVec3,
    /// The light added when the scene defines none (an ambient light does
    /// not count): intensity, direction.
    pub fallback_light: (DVec3, DVec3),
    /// Inner and outer angle of a spotlight written without them, degrees.
    pub spot_angles: (f64, f64),
    pub atmosphere_index: f64,
    pub atmosphere_index_is_integer: bool,
    /// What a component that a surface does not set is.
    pub unset_surface: SurfaceAttributes,
    /// Whether an unset index of refraction is the atmosphere's (the
    /// Guide) rather than `unset_surface.index`.
    pub unset_index_is_atmosphere: bool,
    /// The surface of an object that has none.
    pub default_surface: SurfaceAttributes,
    /// Whether `fogdeck` tests a ray's slope truncated to an integer, as
    /// the program's `abs` does: then only a vertical ray is fogged.
    pub fogdeck_truncates_slope: bool,
}

const RAYSHADE4_DEFAULT_SURFACE: SurfaceAttributes = SurfaceAttributes {
    ambient: DVec3::splat(0.1),
    diffuse: DVec3::splat(0.6),
    specular: DVec3::splat(0.5),
    body: DVec3::ONE,
    specpow: 12.0,
    reflect: 0.0,
    transp: 0.0,
    index: 1.0,
    extinct: 1.0,
    translucency: 0.0,
    translucent_color: DVec3::ZERO,
    translucent_specpow: 12.0,
    noshadow: false,
};

impl Defaults {
    pub const GUIDE: Defaults = Defaults {
        eye: DVec3::new(0.0, -8.0, 0.0),
        look: DVec3::ZERO,
        up: DVec3::Z,
        hfov: 45.0,
        vfov_rule: VfovRule::SquarePixels,
        screen: [512, 512],
        aperture: 0.0,
        max_depth: 15,
        cutoff: DVec3::splat(0.002),
        samples: 3,
        jitter: true,
        contrast: DVec3::new(0.25, 0.2, 0.4),
        background: DVec3::ZERO,
        box_filter_width: 1.0,
        gauss_filter_width: 1.8,
        report_lines: 10,
        crop: [0.0, 1.0, 0.0, 1.0],
        frames: 1,
        start_time: 0.0,
        shutter: 0.0,
        frame_length: 1.0,
        ambient_light: DVec3::ONE,
        fallback_light: (DVec3::ONE, DVec3::new(1.0, -1.0, 1.0)),
        spot_angles: (180.0, 180.0),
        atmosphere_index: 1.0,
        atmosphere_index_is_integer: false,
        unset_surface: SurfaceAttributes {
            ambient: DVec3::ZERO,
            diffuse: DVec3::ZERO,
            specular: DVec3::ZERO,
            body: DVec3::ZERO,
            specpow: 0.0,
            reflect: 0.0,
            transp: 0.0,
            index: 1.0,
            extinct: 0.0,
            translucency: 0.0,
            translucent_color: DVec3::ZERO,
            translucent_specpow: 0.0,
            noshadow: false,
        },
        unset_index_is_atmosphere: true,
        default_surface: RAYSHADE4_DEFAULT_SURFACE,
        fogdeck_truncates_slope: false,
    };

    pub const RAYSHADE4: Defaults = Defaults {
        eye: DVec3::new(0.0, -10.0, 0.0),
        vfov_rule: VfovRule::Linear,
        max_depth: 5,
        contrast: DVec3::new(0.2, 0.15, 0.3),
        spot_angles: (0.0, 0.0),
        atmosphere_index_is_integer: true,
        unset_surface: SurfaceAttributes {
            body: DVec3::ONE,
            specpow: 15.0,
            extinct: 1.0,
            translucent_specpow: 15.0,
            ..Defaults::GUIDE.unset_surface
        },
        unset_index_is_atmosphere: false,
        fogdeck_truncates_slope: true,
        ..Defaults::GUIDE
    };

    pub fn of(convention: Convention) -> &'static Defaults {
        match convention {
            Convention::Guide => &Defaults::GUIDE,
            Convention::Rayshade4 => &Defaults::RAYSHADE4,
        }
    }
}
