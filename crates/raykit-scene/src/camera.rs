//! The camera (Guide, chapter 3) and the view derived from it.

use glam::DVec3;
use raykit_parser::ast::{self, ItemKind};

use crate::build::Builder;
use crate::convention::{Defaults, VfovRule};
use crate::settings::Setting;
use crate::transform::Transform;

#[derive(Clone, PartialEq, Debug)]
pub struct Camera {
    pub eye: Setting<DVec3>,
    /// Transformations written after `eyep`: rayshade 4.0 reads them and
    /// ignores them (the code applying them is commented out), so `eye`
    /// is the point as written.
    pub eye_transform: Option<Box<Transform>>,
    pub look: Setting<DVec3>,
    pub up: Setting<DVec3>,
    /// Degrees.
    pub hfov: Setting<f64>,
    /// Degrees, when written; see [`View::vfov`] for the one used.
    pub vfov: Setting<Option<f64>>,
    /// Where the vfov of the last `fov` is written.
    pub vfov_written: Option<raykit_span::Span>,
    pub aperture: Setting<f64>,
    /// When not written: the distance from the eye to the look point.
    pub focal_distance: Setting<Option<f64>>,
    /// No default: stereo rendering needs it.
    pub eye_separation: Setting<Option<f64>>,
}

impl Camera {
    pub(crate) fn new(defaults: &Defaults) -> Self {
        Camera {
            eye: Setting::default_value(defaults.eye),
            eye_transform: None,
            look: Setting::default_value(defaults.look),
            up: Setting::default_value(defaults.up),
            hfov: Setting::default_value(defaults.hfov),
            vfov: Setting::default_value(None),
            vfov_written: None,
            aperture: Setting::default_value(defaults.aperture),
            focal_distance: Setting::default_value(None),
            eye_separation: Setting::default_value(None),
        }
    }

    pub fn eye_to_look(&self) -> f64 {
        self.eye.value.distance(self.look.value)
    }

    /// The view for a screen of `screen` pixels, deriving what was not
    /// written by `rule`.
    pub fn view(&self, screen: [i32; 2], rule: VfovRule) -> View {
        let hfov = self.hfov.value;
        let [x, y] = screen.map(f64::from);
        let vfov_square_pixels = vfov_for_square_pixels(hfov, x, y);
        let vfov_linear = hfov * y / x;
        let derived = match rule {
            VfovRule::SquarePixels => vfov_square_pixels,
            VfovRule::Linear => vfov_linear,
        };
        View {
            hfov,
            vfov: self.vfov.value.unwrap_or(derived),
            vfov_square_pixels,
            vfov_linear,
            aspect_ratio: x / y,
            eye_to_look: self.eye_to_look(),
            focal_distance: self
                .focal_distance
                .value
                .unwrap_or_else(|| self.eye_to_look()),
        }
    }
}

/// 2·atan(tan(hfov/2)·y/x), in degrees: the vfov at which pixels cover
/// square areas (hfov 45 at 640 x 480 gives 34.52).
pub fn vfov_for_square_pixels(hfov: f64, x: f64, y: f64) -> f64 {
    2.0 * ((hfov / 2.0).to_radians().tan() * y / x)
        .atan()
        .to_degrees()
}

/// What the camera's settings imply.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct View {
    pub hfov: f64,
    /// As written, or else derived by the scene's convention.
    pub vfov: f64,
    /// The Guide's derivation (square pixels).
    pub vfov_square_pixels: f64,
    /// rayshade 4.0's derivation, hfov·yres/xres (hfov 45 at 640 x 480
    /// gives 33.75).
    pub vfov_linear: f64,
    /// Width over height of the screen.
    pub aspect_ratio: f64,
    pub eye_to_look: f64,
    pub focal_distance: f64,
}

impl Builder {
    pub(crate) fn camera_item(&mut self, item: &ast::Item) {
        let keyword = crate::build::keyword(&item.kind);
        match &item.kind {
            ItemKind::Eyep(eyep) => {
                let ast::Eyep {
                    position,
                    transforms,
                } = &**eyep;
                let eye = self.vector(position, keyword);
                self.set(|s| &mut s.camera.eye, eye, item, keyword);
                self.scene.camera.eye_transform = self.transform(transforms).map(Box::new);
                if let Some(first) = transforms.first() {
                    self.warn(
                        "eyep-transform-ignored",
                        first.span.join(transforms[transforms.len() - 1].span),
                        "rayshade 4.0 ignores transformations after `eyep`",
                        "the eye stays at the point written",
                    );
                }
            }
            ItemKind::Lookp(v) => {
                let look = self.vector(v, keyword);
                self.set(|s| &mut s.camera.look, look, item, keyword);
            }
            ItemKind::Up(v) => {
                let up = self.vector(v, keyword);
                self.set(|s| &mut s.camera.up, up, item, keyword);
            }
            ItemKind::Fov {
                horizontal,
                vertical,
            } => {
                let hfov = self.number(horizontal, keyword);
                let vfov = vertical.as_ref().map(|v| self.number(v, keyword));
                self.set(|s| &mut s.camera.hfov, hfov, item, keyword);
                // Part of the same setting: a second `fov` already warned.
                self.scene.camera.vfov = Setting {
                    value: vfov,
                    set_at: Some(item.span),
                };
                self.scene.camera.vfov_written = vertical.as_ref().map(|v| v.span);
            }
            ItemKind::Aperture(e) => {
                let aperture = self.number(e, keyword);
                self.set(|s| &mut s.camera.aperture, aperture, item, keyword);
            }
            ItemKind::Focaldist(e) => {
                let distance = self.number(e, keyword);
                self.set(
                    |s| &mut s.camera.focal_distance,
                    Some(distance),
                    item,
                    keyword,
                );
            }
            ItemKind::Eyesep(e) => {
                let separation = self.number(e, keyword);
                self.set(
                    |s| &mut s.camera.eye_separation,
                    Some(separation),
                    item,
                    keyword,
                );
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::new(&Defaults::GUIDE)
    }

    #[test]
    fn vfov_derivations_differ_for_wide_screens() {
        let view = camera().view([640, 480], VfovRule::SquarePixels);
        assert!(
            (view.vfov_square_pixels - 34.52).abs() < 0.005,
            "{}",
            view.vfov_square_pixels
        );
        assert_eq!(view.vfov_linear, 33.75);
        assert_eq!(view.vfov, view.vfov_square_pixels);
        assert_eq!(camera().view([640, 480], VfovRule::Linear).vfov, 33.75);
        assert!((view.aspect_ratio - 4.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn square_screens_agree() {
        let view = camera().view([512, 512], VfovRule::SquarePixels);
        assert!((view.vfov - 45.0).abs() < 1e-12);
        assert_eq!(view.vfov_linear, 45.0);
    }

    #[test]
    fn written_vfov_wins_and_focal_distance_defaults_to_look_distance() {
        let mut camera = camera();
        camera.vfov.value = Some(30.0);
        camera.eye.value = DVec3::new(0.0, -9.0, 4.0);
        camera.look.value = DVec3::new(0.0, 0.0, 3.5);
        let view = camera.view([400, 400], VfovRule::SquarePixels);
        assert_eq!(view.vfov, 30.0);
        assert_eq!(view.focal_distance, (81.0f64 + 0.25).sqrt());
        assert_eq!(view.eye_to_look, view.focal_distance);
    }
}
