//! Surface attributes as written: refraction and colours.

use raykit_diagnostics::{Diagnostic, Severity};
use raykit_scene::{Attribute, SurfaceId};

use crate::{number, vector, Context};

pub(crate) fn check(cx: &mut Context<'_>) {
    let scene = cx.scene;
    let default_index = scene.defaults().default_surface.index;
    for surface in scene
        .surfaces
        .iter()
        .skip(SurfaceId::DEFAULT.0 as usize + 1)
    {
        let attributes = &surface.attributes;
        let index_at = surface.written_at(Attribute::Index);
        if let Some(span) = index_at.filter(|_| attributes.index <= 0.0) {
            cx.report(Diagnostic::error(
                "non-positive-index",
                span,
                format!(
                    "the index of refraction is {}; it must be positive",
                    number(attributes.index)
                ),
            ));
        }
        if let Some(span) = surface.written_at(Attribute::Transp) {
            if attributes.transp > 0.0 && index_at.is_none() && attributes.index == default_index {
                cx.report(
                    Diagnostic::new(
                        Severity::Hint,
                        "transp-without-index",
                        span,
                        format!(
                            "this surface is transparent but has index of refraction {}: it bends no light",
                            number(attributes.index)
                        ),
                    )
                    .with_note("glass is about `index 1.5`, water `index 1.33`"),
                );
            }
        }
        for (attribute, color) in [
            (Attribute::Ambient, attributes.ambient),
            (Attribute::Diffuse, attributes.diffuse),
            (Attribute::Specular, attributes.specular),
            (Attribute::Body, attributes.body),
            (Attribute::Translucency, attributes.translucent_color),
        ] {
            if let Some(span) = surface.written_at(attribute) {
                if color.min_element() < 0.0 {
                    cx.report(Diagnostic::warning(
                        "negative-color",
                        span,
                        format!(
                            "the `{}` colour ({}) has a negative component",
                            attribute.keyword(),
                            vector(color)
                        ),
                    ));
                }
            }
        }
    }
    let background = &scene.render.background;
    if let Some(span) = background
        .set_at
        .filter(|_| background.value.min_element() < 0.0)
    {
        cx.report(Diagnostic::warning(
            "negative-color",
            span,
            format!(
                "the background colour ({}) has a negative component",
                vector(background.value)
            ),
        ));
    }
}
