//! The default medium and its atmospheric effects (Guide, chapter 6).
//!
//! A later `atmosphere` replaces the effects of an earlier one, and its
//! index replaces the earlier index only when it gives one (rayshade's
//! `GlobalEffects`).

use glam::DVec3;
use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, EffectKind as AstEffect};
use raykit_span::Span;

use crate::build::Builder;
use crate::settings::Setting;

#[derive(Clone, Copy, PartialEq, Debug)]
pub enum EffectKind {
    Mist {
        color: DVec3,
        thinness: DVec3,
        zero: f64,
        scale: f64,
    },
    Fog {
        color: DVec3,
        /// Per channel, the distance at which half the colour is fog.
        thinness: DVec3,
    },
    Fogdeck {
        altitude: f64,
        offset: f64,
        scale: DVec3,
        chaos_scale: f64,
        octaves: i32,
        color: DVec3,
        thinness: DVec3,
    },
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Effect {
    pub kind: EffectKind,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Atmosphere {
    /// The index of refraction of the air, by the scene's convention.
    pub index: Setting<f64>,
    /// The index as written, before rayshade 4.0 truncates it.
    pub written_index: Option<f64>,
    pub effects: Vec<Effect>,
}

impl Atmosphere {
    pub(crate) fn new(index: f64) -> Self {
        Atmosphere {
            index: Setting::default_value(index),
            written_index: None,
            effects: Vec::new(),
        }
    }
}

impl Builder {
    pub(crate) fn atmosphere(&mut self, atmosphere: &ast::Atmosphere, item: &ast::Item) {
        if let Some(expr) = &atmosphere.index {
            let written = self.number(expr, "atmosphere");
            let index = if self.defaults.atmosphere_index_is_integer {
                written.trunc()
            } else {
                written
            };
            if index <= 0.0 {
                self.diagnostics.push(
                    Diagnostic::error(
                        "invalid-index",
                        expr.span,
                        "the index of refraction of the atmosphere must be positive",
                    )
                    .with_note(
                        "rayshade 4.0 stops here (it reads the index as an integer: 0.9 is 0)",
                    ),
                );
            }
            self.scene.atmosphere.written_index = Some(written);
            self.set(|s| &mut s.atmosphere.index, index, item, "atmosphere");
        }
        let effects: Vec<Effect> = atmosphere
            .effects
            .iter()
            .map(|effect| {
                let kind = match &effect.kind {
                    AstEffect::Mist {
                        color,
                        thinness,
                        zero,
                        scale,
                    } => EffectKind::Mist {
                        color: self.vector(color, "mist"),
                        thinness: self.vector(thinness, "mist"),
                        zero: self.number(zero, "mist"),
                        scale: self.number(scale, "mist"),
                    },
                    AstEffect::Fog { color, thinness } => EffectKind::Fog {
                        color: self.vector(color, "fog"),
                        thinness: self.vector(thinness, "fog"),
                    },
                    AstEffect::Fogdeck {
                        altitude,
                        offset,
                        scale,
                        chaos_scale,
                        octaves,
                        color,
                        thinness,
                    } => EffectKind::Fogdeck {
                        altitude: self.number(altitude, "fogdeck"),
                        offset: self.number(offset, "fogdeck"),
                        scale: self.vector(scale, "fogdeck"),
                        chaos_scale: self.number(chaos_scale, "fogdeck"),
                        octaves: self.integer(octaves, "fogdeck"),
                        color: self.vector(color, "fogdeck"),
                        thinness: self.vector(thinness, "fogdeck"),
                    },
                };
                Effect {
                    kind,
                    span: effect.span,
                }
            })
            .collect();
        self.scene.atmosphere.effects = effects;
    }
}
