//! Light sources: whether there is one, and whether each makes sense.

use raykit_diagnostics::Diagnostic;
use raykit_scene::LightKind;

use crate::{number, vector, Context};

pub(crate) fn check(cx: &mut Context<'_>) {
    no_light(cx);
    for light in &cx.scene.lights {
        if light.intensity.min_element() < 0.0 {
            cx.report(Diagnostic::warning(
                "negative-intensity",
                light.span,
                format!(
                    "this {} light's intensity ({}) is negative",
                    light.kind.keyword(),
                    vector(light.intensity)
                ),
            ));
        }
        match light.kind {
            LightKind::Extended { radius, .. } if radius <= 0.0 => cx.report(Diagnostic::warning(
                "non-positive-radius",
                light.span,
                format!(
                    "the extended light's radius is {}; it must be positive",
                    number(radius)
                ),
            )),
            LightKind::Spot {
                inner_angle,
                outer_angle,
                angles_written: true,
                ..
            } if inner_angle > outer_angle => cx.report(Diagnostic::warning(
                "spot-angles-reversed",
                light.span,
                format!(
                    "the spot light's inner angle {} is above its outer angle {}",
                    number(inner_angle),
                    number(outer_angle)
                ),
            )),
            LightKind::Area {
                u_samples,
                v_samples,
                ..
            } if u_samples < 1 || v_samples < 1 => cx.report(Diagnostic::error(
                "area-light-samples",
                light.span,
                format!(
                    "an area light needs at least 1 sample along each edge; this one has {u_samples} by {v_samples}"
                ),
            )),
            _ => {}
        }
    }
}

fn no_light(cx: &mut Context<'_>) {
    if cx.scene.light_count() > 0 || !cx.has_objects() {
        return;
    }
    let Some(fallback) = cx.scene.fallback_light() else {
        return;
    };
    let first = match &cx.scene.node(cx.scene.world).kind {
        raykit_scene::NodeKind::Aggregate(world) => world.children[0],
        _ => return,
    };
    let direction = match fallback.kind {
        LightKind::Directional { direction } => vector(direction),
        _ => String::new(),
    };
    cx.report(
        Diagnostic::warning(
            "no-light",
            cx.scene.node(first).span,
            "this scene has objects but no light source",
        )
        .with_label("the first object")
        .with_note(format!(
            "rayshade adds a directional light of intensity {} towards ({direction}); besides it there is only ambient light",
            vector(fallback.intensity)
        )),
    );
}
