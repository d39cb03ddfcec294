//! Files a scene reads when it is rendered (heightfields, image textures,
//! colormaps), and `outfile`. `#include` files are the preprocessor's:
//! it reports `include-not-found` itself.

use raykit_diagnostics::Diagnostic;
use raykit_scene::{DataSearch, NodeKind, Primitive, TextureKind};
use raykit_span::Span;

use crate::Context;

pub(crate) fn check(cx: &mut Context<'_>) {
    if let Some(span) = cx.scene.render.outfile.set_at {
        cx.report(
            Diagnostic::new(
                raykit_diagnostics::Severity::Info,
                "outfile-ignored",
                span,
                "`raykit render` ignores `outfile`",
            )
            .with_note(
                "it writes the image where its own `-o` says; rayshade itself honours `outfile`",
            ),
        );
    }
    if !cx.runs("file-not-found") {
        return;
    }
    let mut wanted: Vec<(&str, &str, Span)> = Vec::new();
    for node in &cx.scene.nodes {
        if let NodeKind::Primitive(Primitive::Heightfield { file }) = &node.kind {
            wanted.push(("heightfield", file, node.span));
        }
        for texture in node.textures() {
            match &texture.kind {
                TextureKind::Image(image) => wanted.push(("image", &image.file, texture.span)),
                TextureKind::Marble {
                    colormap: Some(map),
                }
                | TextureKind::Fbm {
                    colormap: Some(map),
                    ..
                }
                | TextureKind::Mount { colormap: map, .. } => {
                    wanted.push(("colormap", map, texture.span))
                }
                _ => {}
            }
        }
    }
    let root = cx.analysis.db.get(cx.analysis.root).path.as_deref();
    let search = DataSearch::new(root, &cx.settings.include_dirs);
    for (what, file, span) in wanted {
        let tried = search.candidates(file);
        if tried.iter().any(|path| path.is_file()) {
            continue;
        }
        let mut diagnostic = Diagnostic::error(
            "file-not-found",
            span,
            format!("cannot find the {what} file `{file}`"),
        );
        for path in &tried {
            diagnostic = diagnostic.with_note(format!("looked for {}", path.display()));
        }
        cx.report(diagnostic);
    }
}
