//! Colour swatches: every colour written as three plain numbers, where
//! an editor can show and pick it.

use raykit_analysis::Analysis;
use raykit_parser::ast::{
    Color, ExprKind, Intensity, Item, ItemKind, ObjectKind, Surface, SurfaceComponentKind,
    TextureKind,
};
use raykit_span::Span;

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Swatch {
    /// The three numbers.
    pub span: Span,
    pub rgb: [f64; 3],
}

fn swatch(color: &Color) -> Option<Swatch> {
    let mut rgb = [0.0; 3];
    for (slot, expr) in rgb.iter_mut().zip(&color.0) {
        let ExprKind::Number(value) = expr.kind else {
            return None;
        };
        *slot = value;
    }
    Some(Swatch {
        span: color.span(),
        rgb,
    })
}

fn surface_swatches(surface: &Surface, out: &mut Vec<Swatch>) {
    for component in &surface.components {
        match &component.kind {
            SurfaceComponentKind::Ambient(color)
            | SurfaceComponentKind::Diffuse(color)
            | SurfaceComponentKind::Specular(color)
            | SurfaceComponentKind::Body(color)
            | SurfaceComponentKind::Translu { color, .. } => out.extend(swatch(color)),
            _ => {}
        }
    }
}

/// The colours of `ambient`, `diffuse`, `specular`, `body`, `background` and
/// lights in the root file.
pub fn document_colors(analysis: &Analysis) -> Vec<Swatch> {
    let mut found = Vec::new();
    let mut stack: Vec<&Item> = analysis.parse.file.items.iter().collect();
    while let Some(item) = stack.pop() {
        match &item.kind {
            ItemKind::Background(color) => found.extend(swatch(color)),
            ItemKind::Light(light) => {
                if let Intensity::Color(color) = &light.intensity {
                    found.extend(swatch(color));
                }
            }
            ItemKind::SurfaceDef(definition) => {
                if let Some(surface) = &definition.surface {
                    surface_swatches(surface, &mut found);
                }
            }
            ItemKind::ApplySurf(surface) => surface_swatches(surface, &mut found),
            ItemKind::Instance(_) | ItemKind::NameDef(_) => {
                let instance = match &item.kind {
                    ItemKind::Instance(instance) => &**instance,
                    ItemKind::NameDef(definition) => &definition.instance,
                    _ => continue,
                };
                match &instance.object.kind {
                    ObjectKind::Primitive {
                        surface: Some(surface),
                        ..
                    }
                    | ObjectKind::Reference {
                        surface: Some(surface),
                        ..
                    }
                    | ObjectKind::Invalid {
                        surface: Some(surface),
                    } => surface_swatches(surface, &mut found),
                    ObjectKind::Aggregate(aggregate) => stack.extend(&aggregate.items),
                    _ => {}
                }
                for texture in &instance.textures {
                    if let TextureKind::Checker(surface)
                    | TextureKind::Blotch { surface, .. }
                    | TextureKind::Stripe { surface, .. } = &texture.kind
                    {
                        surface_swatches(surface, &mut found);
                    }
                }
            }
            _ => {}
        }
    }
    found.retain(|swatch| swatch.span.file == analysis.root);
    found.sort_by_key(|swatch| swatch.span.start);
    found
}

/// How a picked colour is written back: three numbers from 0 to 1.
pub fn color_text(rgb: [f64; 3]) -> String {
    rgb.map(|c| {
        let rounded = (c.clamp(0.0, 1.0) * 1000.0).round() / 1000.0;
        format!("{rounded}")
    })
    .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn swatches_for_every_written_colour() {
        let text = "background .1 .3 .8\nlight 1 .9 .8 point 0 0 5\nsurface red ambient .2 0 0 diffuse (x) 0 0\nsphere specular 1 1 1 1 0 0 0\n";
        let analysis = analyse(text);
        let found: Vec<(&str, [f64; 3])> = document_colors(&analysis)
            .into_iter()
            .map(|s| (&text[s.span.range()], s.rgb))
            .collect();
        assert_eq!(
            found,
            vec![
                (".1 .3 .8", [0.1, 0.3, 0.8]),
                ("1 .9 .8", [1.0, 0.9, 0.8]),
                (".2 0 0", [0.2, 0.0, 0.0]),
                ("1 1 1", [1.0, 1.0, 1.0]),
            ],
            "an expression is no swatch"
        );
        assert_eq!(color_text([0.5, 1.2, 0.33333]), "0.5 1 0.333");
    }
}
