//! Light sources (Guide, chapter 4).
//!
//! All six kinds are kept in [`crate::Scene::lights`] in file order. The
//! ambient "light" is a setting rather than a source: only the last one
//! counts ([`crate::Scene::ambient_light`]), and it does not count as a
//! light when rayshade decides whether to add its fallback directional
//! light ([`crate::Scene::fallback_light`]).

use glam::DVec3;
use raykit_parser::ast;
use raykit_span::Span;

use crate::build::Builder;

#[derive(Clone, Copy, PartialEq, Debug)]
pub enum LightKind {
    Ambient,
    Point {
        position: DVec3,
    },
    /// Towards `direction` from every point it lights.
    Directional {
        direction: DVec3,
    },
    Extended {
        radius: f64,
        position: DVec3,
    },
    Spot {
        from: DVec3,
        to: DVec3,
        /// The exponent of the cosine fall-off.
        falloff: f64,
        /// Degrees: where the fall-off begins and where it reaches zero.
        inner_angle: f64,
        outer_angle: f64,
        angles_written: bool,
    },
    /// A quadrilateral sampled at `u_samples` x `v_samples` points.
    Area {
        corner: DVec3,
        u_corner: DVec3,
        u_samples: i32,
        v_corner: DVec3,
        v_samples: i32,
    },
}

impl LightKind {
    pub fn keyword(&self) -> &'static str {
        match self {
            LightKind::Ambient => "ambient",
            LightKind::Point { .. } => "point",
            LightKind::Directional { .. } => "directional",
            LightKind::Extended { .. } => "extended",
            LightKind::Spot { .. } => "spot",
            LightKind::Area { .. } => "area",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Light {
    pub kind: LightKind,
    pub intensity: DVec3,
    /// False after `noshadow`.
    pub casts_shadows: bool,
    pub span: Span,
    /// The light type keyword.
    pub kind_span: Span,
}

impl Builder {
    pub(crate) fn light(&mut self, light: &ast::Light, item: &ast::Item) {
        let intensity = self.intensity(&light.intensity, "light");
        let kind = match &light.kind {
            ast::LightKind::Ambient => LightKind::Ambient,
            ast::LightKind::Point { position } => LightKind::Point {
                position: self.vector(position, "light"),
            },
            ast::LightKind::Directional { direction } => LightKind::Directional {
                direction: self.vector(direction, "light"),
            },
            ast::LightKind::Extended { radius, position } => LightKind::Extended {
                radius: self.number(radius, "light"),
                position: self.vector(position, "light"),
            },
            ast::LightKind::Spot {
                from,
                to,
                falloff,
                angles,
            } => {
                let from = self.vector(from, "light");
                let to = self.vector(to, "light");
                let falloff = self.number(falloff, "light");
                let (inner_angle, outer_angle) = match angles {
                    Some((inner, outer)) => {
                        (self.number(inner, "light"), self.number(outer, "light"))
                    }
                    None => self.defaults.spot_angles,
                };
                LightKind::Spot {
                    from,
                    to,
                    falloff,
                    inner_angle,
                    outer_angle,
                    angles_written: angles.is_some(),
                }
            }
            ast::LightKind::Area {
                corner,
                u_corner,
                u_samples,
                v_corner,
                v_samples,
            } => LightKind::Area {
                corner: self.vector(corner, "light"),
                u_corner: self.vector(u_corner, "light"),
                u_samples: self.integer(u_samples, "light"),
                v_corner: self.vector(v_corner, "light"),
                v_samples: self.integer(v_samples, "light"),
            },
        };
        if kind == LightKind::Ambient {
            self.set(|s| &mut s.ambient_light, intensity, item, "light ambient");
        }
        self.scene.lights.push(Light {
            kind,
            intensity,
            casts_shadows: !light.noshadow,
            span: item.span,
            kind_span: light.kind_span,
        });
    }
}
