//! Surfaces: named, inline, copied and modified, shared by id.
//!
//! As in rayshade's grammar: a surface name alone shares that surface; a
//! name (or `cursurf`) followed by components is a copy of it with those
//! components changed; components alone start from the unset values (see
//! [`crate::Defaults::unset_surface`]). `surface NAME ...` stores a copy
//! under the name. `cursurf` is the block's `applysurf` surface, or the
//! default surface when there is none.
//!
//! Which surface an object is drawn with is decided bottom-up, as in
//! rayshade's `GetShadingSurf`: the surface bound closest to the primitive
//! wins — its own, else that of the aggregate or named-object instance
//! around it, and so on outwards — and the default surface when none is.
//! An object written without a surface is bound to its block's
//! `applysurf` surface, if the block has one. (rayshade 4.0 forgets this
//! for a `heightfield`; raykit follows the Guide, which makes no exception.)

use glam::DVec3;
use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, SmolStr, SurfaceBase, SurfaceComponentKind};
use raykit_span::Span;

use crate::build::Builder;
use crate::names::{NameKind, Target};

/// An index into [`crate::Scene::surfaces`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SurfaceId(pub u32);

impl SurfaceId {
    /// The surface of objects that have none; always the first.
    pub const DEFAULT: SurfaceId = SurfaceId(0);
}

/// The resolved appearance of a surface.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct SurfaceAttributes {
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    /// The colour of light transmitted through the object.
    pub body: DVec3,
    pub specpow: f64,
    pub reflect: f64,
    pub transp: f64,
    pub index: f64,
    pub extinct: f64,
    /// `translu`: strength, diffusely transmitted colour, specular exponent.
    pub translucency: f64,
    pub translucent_color: DVec3,
    pub translucent_specpow: f64,
    pub noshadow: bool,
}

/// One keyword of a surface description.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Attribute {
    Ambient,
    Diffuse,
    Specular,
    Body,
    Specpow,
    Reflect,
    Transp,
    Index,
    Extinct,
    Translucency,
    Noshadow,
}

impl Attribute {
    pub const COUNT: usize = 11;

    pub fn keyword(self) -> &'static str {
        match self {
            Attribute::Ambient => "ambient",
            Attribute::Diffuse => "diffuse",
            Attribute::Specular => "specular",
            Attribute::Body => "body",
            Attribute::Specpow => "specpow",
            Attribute::Reflect => "reflect",
            Attribute::Transp => "transp",
            Attribute::Index => "index",
            Attribute::Extinct => "extinct",
            Attribute::Translucency => "translu",
            Attribute::Noshadow => "noshadow",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SurfaceOrigin {
    /// The surface of objects that have none (the Guide's "white plastic").
    Default,
    /// Components written from scratch (inline, or `surface NAME comps`).
    Components,
    /// A copy of another surface, changed by the components written after.
    Copy { of: SurfaceId },
}

#[derive(Clone, PartialEq, Debug)]
pub struct Surface {
    /// `None` for a surface written in place.
    pub name: Option<SmolStr>,
    pub origin: SurfaceOrigin,
    pub attributes: SurfaceAttributes,
    /// Where each attribute was written, by this surface or the one it
    /// copies (indexed by [`Attribute`]); `None` means the default.
    pub written_at: [Option<Span>; Attribute::COUNT],
    pub span: Span,
}

impl Surface {
    pub fn written_at(&self, attribute: Attribute) -> Option<Span> {
        self.written_at[attribute as usize]
    }
}

impl Builder {
    /// The surface a use denotes; `None` for an undefined name alone (the
    /// error is reported, and the object falls back as if it had none).
    pub(crate) fn surface(
        &mut self,
        surface: &ast::Surface,
        applied: Option<SurfaceId>,
    ) -> Option<SurfaceId> {
        let base = match &surface.base {
            SurfaceBase::Named(name) => match self.scope.lookup(NameKind::Surface, name) {
                Some(Target::Surface(id)) => Some(id),
                _ => None,
            },
            SurfaceBase::Cursurf(_) => Some(applied.unwrap_or(SurfaceId::DEFAULT)),
            SurfaceBase::Inline => None,
        };
        if surface.components.is_empty() {
            base
        } else {
            Some(self.changed_surface(base, surface))
        }
    }

    /// A new surface: `base` (the unset values if `None`) changed by the
    /// components of `surface`. Kept out of line: nearly every object of a
    /// large scene shares a named surface, and should not pay for setting
    /// up the frame this needs.
    #[inline(never)]
    fn changed_surface(&mut self, base: Option<SurfaceId>, surface: &ast::Surface) -> SurfaceId {
        let (mut attributes, mut written_at, origin) = match base {
            Some(id) => {
                let copied = &self.scene.surfaces[id.0 as usize];
                (
                    copied.attributes,
                    copied.written_at,
                    SurfaceOrigin::Copy { of: id },
                )
            }
            None => (
                self.defaults.unset_surface,
                [None; Attribute::COUNT],
                SurfaceOrigin::Components,
            ),
        };
        for component in &surface.components {
            self.apply_component(component, &mut attributes, &mut written_at);
        }
        self.add_surface(Surface {
            name: None,
            origin,
            attributes,
            written_at,
            span: surface.span,
        })
    }

    fn apply_component(
        &mut self,
        component: &ast::SurfaceComponent,
        attributes: &mut SurfaceAttributes,
        written_at: &mut [Option<Span>; Attribute::COUNT],
    ) {
        let attribute = match &component.kind {
            SurfaceComponentKind::Ambient(c) => {
                attributes.ambient = self.vector(c, "ambient");
                Attribute::Ambient
            }
            SurfaceComponentKind::Diffuse(c) => {
                attributes.diffuse = self.vector(c, "diffuse");
                Attribute::Diffuse
            }
            SurfaceComponentKind::Specular(c) => {
                attributes.specular = self.vector(c, "specular");
                Attribute::Specular
            }
            SurfaceComponentKind::Body(c) => {
                attributes.body = self.vector(c, "body");
                Attribute::Body
            }
            SurfaceComponentKind::Specpow(e) => {
                attributes.specpow = self.number(e, "specpow");
                Attribute::Specpow
            }
            SurfaceComponentKind::Reflect(e) => {
                attributes.reflect = self.number(e, "reflect");
                Attribute::Reflect
            }
            SurfaceComponentKind::Transp(e) => {
                attributes.transp = self.number(e, "transp");
                Attribute::Transp
            }
            SurfaceComponentKind::Index(e) => {
                attributes.index = self.number(e, "index");
                Attribute::Index
            }
            SurfaceComponentKind::Extinct(e) => {
                attributes.extinct = self.number(e, "extinct");
                Attribute::Extinct
            }
            SurfaceComponentKind::Translu {
                strength,
                color,
                specpow,
            } => {
                attributes.translucency = self.number(strength, "translu");
                attributes.translucent_color = self.vector(color, "translu");
                attributes.translucent_specpow = self.number(specpow, "translu");
                Attribute::Translucency
            }
            SurfaceComponentKind::Noshadow => {
                attributes.noshadow = true;
                Attribute::Noshadow
            }
        };
        written_at[attribute as usize] = Some(component.span);
    }

    pub(crate) fn add_surface(&mut self, surface: Surface) -> SurfaceId {
        self.scene.surfaces.push(surface);
        SurfaceId(self.scene.surfaces.len() as u32 - 1)
    }

    /// `surface NAME [Surface]`.
    pub(crate) fn surface_definition(
        &mut self,
        definition: &ast::SurfaceDef,
        item: Span,
        applied: Option<SurfaceId>,
    ) {
        let surfaces_before = self.scene.surfaces.len();
        let described = definition
            .surface
            .as_ref()
            .and_then(|s| self.surface(s, applied));
        let id = match described {
            // Components were written: the new surface is this one.
            Some(id) if id.0 as usize >= surfaces_before => id,
            Some(shared) => {
                let copied = self.scene.surfaces[shared.0 as usize].clone();
                self.add_surface(Surface {
                    origin: SurfaceOrigin::Copy { of: shared },
                    ..copied
                })
            }
            // `surface NAME` alone is black: rayshade's fresh surface.
            None => self.add_surface(Surface {
                name: None,
                origin: SurfaceOrigin::Components,
                attributes: self.defaults.unset_surface,
                written_at: [None; Attribute::COUNT],
                span: item,
            }),
        };
        let surface = &mut self.scene.surfaces[id.0 as usize];
        surface.name = Some(definition.name.text.clone());
        surface.span = item;
        if let Some(previous) = self
            .scope
            .define(&definition.name, item, Target::Surface(id))
        {
            let previous = self.scope.index.definition(previous).span;
            self.diagnostics.push(
                Diagnostic::warning(
                    "duplicate-definition",
                    definition.name.span,
                    format!("surface `{}` is defined again", definition.name.text),
                )
                .with_label("defined again here")
                .with_related(previous, "first defined here")
                .with_note(
                    "rayshade 4.0 warns \"Redefinition of surface\" and uses this definition from here on; \
                     uses above keep the first one",
                ),
            );
        }
    }
}
