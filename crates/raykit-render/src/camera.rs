//! The camera (Guide, chapter 3): a pinhole or a lens of radius
//! `aperture` focused at `focaldist`, optionally one eye of a stereo pair.
//!
//! The screen is a rectangle in the focal plane, centred on the view
//! direction, `2 d tan(hfov/2)` wide and `2 d tan(vfov/2)` high at focal
//! distance `d`. Every ray goes from a point of the lens to a point of that
//! rectangle, so what lies in the focal plane is sharp. For stereo the
//! lens moves half the separation left or right along the screen's
//! horizontal axis and the rectangle stays, so the two views agree in the
//! focal plane (objects in front of it stand out of the screen, as the
//! Guide describes).

use glam::DVec3;
use raykit_scene::View;

use crate::ray::Ray;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Eye {
    Left,
    Right,
}

#[derive(Clone, Copy, Debug)]
pub struct Camera {
    lens_center: DVec3,
    screen_center: DVec3,
    /// From the screen's centre to its right and top edges.
    half_right: DVec3,
    half_up: DVec3,
    /// Unit vectors spanning the lens.
    lens_right: DVec3,
    lens_up: DVec3,
    aperture: f64,
    /// The screen's size in pixels.
    width: f64,
    height: f64,
}

/// Clamps a field of view into the open range a camera can have.
fn usable_fov(degrees: f64) -> f64 {
    if degrees.is_finite() {
        degrees.clamp(1e-6, 179.999)
    } else {
        45.0
    }
}

impl Camera {
    /// `eye_separation` applies when `eye` is given.
    pub fn new(
        scene: &raykit_scene::Camera,
        view: &View,
        screen: [u32; 2],
        eye: Option<(Eye, f64)>,
    ) -> Camera {
        let eye_point = finite_or(scene.eye.value, DVec3::new(0.0, -8.0, 0.0));
        let look = finite_or(scene.look.value, DVec3::ZERO);
        let forward = (look - eye_point).try_normalize().unwrap_or(DVec3::Y);
        let up = finite_or(scene.up.value, DVec3::Z);
        // The up vector need be neither orthogonal to the view nor of unit
        // length: only its part across the view counts.
        let right = forward
            .cross(up)
            .try_normalize()
            .unwrap_or_else(|| forward.any_orthonormal_vector());
        let screen_up = right.cross(forward);
        let focal = if view.focal_distance.is_finite() && view.focal_distance > 0.0 {
            view.focal_distance
        } else {
            1.0
        };
        let half_width = focal * (usable_fov(view.hfov).to_radians() / 2.0).tan();
        let half_height = focal * (usable_fov(view.vfov).to_radians() / 2.0).tan();
        let shift = match eye {
            Some((Eye::Left, separation)) => -0.5 * separation,
            Some((Eye::Right, separation)) => 0.5 * separation,
            None => 0.0,
        };
        let shift = if shift.is_finite() { shift } else { 0.0 };
        let aperture = scene.aperture.value;
        Camera {
            lens_center: eye_point + right * shift,
            screen_center: eye_point + forward * focal,
            half_right: right * half_width,
            half_up: screen_up * half_height,
            lens_right: right,
            lens_up: screen_up,
            aperture: if aperture.is_finite() {
                aperture.abs()
            } else {
                0.0
            },
            width: f64::from(screen[0].max(1)),
            height: f64::from(screen[1].max(1)),
        }
    }

    pub fn has_lens(&self) -> bool {
        self.aperture > 0.0
    }

    /// The ray through screen position (`x`, `y`) in pixels (y up, from the
    /// bottom-left corner), from the lens point `lens` in [0, 1)^2.
    pub fn ray(&self, x: f64, y: f64, lens: [f64; 2]) -> Ray {
        let sx = 2.0 * x / self.width - 1.0;
        let sy = 2.0 * y / self.height - 1.0;
        let target = self.screen_center + self.half_right * sx + self.half_up * sy;
        let origin = if self.aperture > 0.0 {
            // Uniform on the disc: sqrt for the radius keeps the density even.
            let radius = self.aperture * lens[0].sqrt();
            let angle = std::f64::consts::TAU * lens[1];
            self.lens_center
                + self.lens_right * (radius * angle.cos())
                + self.lens_up * (radius * angle.sin())
        } else {
            self.lens_center
        };
        Ray::new(
            origin,
            (target - origin).normalize_or(self.screen_center - self.lens_center),
        )
    }
}

fn finite_or(v: DVec3, fallback: DVec3) -> DVec3 {
    if v.is_finite() {
        v
    } else {
        fallback
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use raykit_scene::{Defaults, VfovRule};

    fn scene_camera() -> raykit_scene::Camera {
        // The scene model has no public constructor; an empty scene has
        // the default camera, here the Guide's, the eye at (0, -8, 0).
        let options = raykit_scene::BuildOptions {
            convention: raykit_scene::Convention::Guide,
            ..Default::default()
        };
        raykit_scene::build(&Default::default(), &options)
            .scene
            .camera
    }

    #[test]
    fn centre_ray_looks_at_the_look_point() {
        let camera = scene_camera();
        let view = camera.view([64, 64], VfovRule::SquarePixels);
        let c = Camera::new(&camera, &view, [64, 64], None);
        let ray = c.ray(32.0, 32.0, [0.0, 0.0]);
        assert_eq!(ray.origin, Defaults::GUIDE.eye);
        assert!((ray.direction - DVec3::Y).length() < 1e-12);
        // The right edge is hfov/2 off the axis.
        let edge = c.ray(64.0, 32.0, [0.0, 0.0]);
        let angle = edge.direction.angle_between(DVec3::Y).to_degrees();
        assert!((angle - 22.5).abs() < 1e-9, "{angle}");
        assert!(edge.direction.x > 0.0, "x runs left to right");
        let top = c.ray(32.0, 64.0, [0.0, 0.0]);
        assert!(top.direction.z > 0.0, "y runs bottom to top");
    }

    #[test]
    fn stereo_eyes_move_along_the_screen_axis_and_agree_in_the_focal_plane() {
        let camera = scene_camera();
        let view = camera.view([64, 64], VfovRule::SquarePixels);
        let left = Camera::new(&camera, &view, [64, 64], Some((Eye::Left, 1.0)));
        let right = Camera::new(&camera, &view, [64, 64], Some((Eye::Right, 1.0)));
        let (l, r) = (
            left.ray(10.0, 20.0, [0.0; 2]),
            right.ray(10.0, 20.0, [0.0; 2]),
        );
        assert!((l.origin - DVec3::new(-0.5, -8.0, 0.0)).length() < 1e-12);
        assert!((r.origin - DVec3::new(0.5, -8.0, 0.0)).length() < 1e-12);
        let (tl, tr) = (8.0 / l.direction.y, 8.0 / r.direction.y);
        assert!((l.at(tl) - r.at(tr)).length() < 1e-9);
    }

    #[test]
    fn lens_rays_meet_in_the_focal_plane() {
        let mut camera = scene_camera();
        camera.aperture.value = 0.5;
        let view = camera.view([64, 64], VfovRule::SquarePixels);
        let c = Camera::new(&camera, &view, [64, 64], None);
        let a = c.ray(40.0, 30.0, [0.0, 0.0]);
        let b = c.ray(40.0, 30.0, [0.9, 0.3]);
        assert!(a.origin != b.origin);
        let (ta, tb) = (8.0 / a.direction.y, 8.0 / b.direction.y);
        assert!((a.at(ta) - b.at(tb)).length() < 1e-9);
    }

    #[test]
    fn degenerate_cameras_still_make_rays() {
        let mut camera = scene_camera();
        camera.look.value = camera.eye.value;
        camera.up.value = DVec3::ZERO;
        camera.hfov.value = f64::NAN;
        let view = camera.view([8, 8], VfovRule::SquarePixels);
        let ray = Camera::new(&camera, &view, [8, 8], None).ray(1.0, 1.0, [0.5; 2]);
        assert!(ray.direction.is_finite() && ray.origin.is_finite());
    }
}
