//! Hovers: what a name refers to, and the values the camera derives.

use raykit_analysis::Analysis;
use raykit_lexer::{lex, TokenKind};
use raykit_scene::names::NameAt;
use raykit_span::{FileId, Span};

use crate::arguments::slots;
use crate::keywords::{keyword_doc, KeywordDoc};

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Hover {
    /// What the hover is about.
    pub span: Span,
    pub markdown: String,
}

/// The hover for the token at `offset` in `file`.
pub fn hover(analysis: &Analysis, file: FileId, offset: u32) -> Option<Hover> {
    if let Some(found) = analysis.scene.names.at(file, offset) {
        return Some(name_hover(analysis, found));
    }
    let source = analysis.db.get(file);
    let lines = source.lines();
    let line = lines
        .line_col(&source.text, offset, raykit_span::Encoding::Utf8)
        .line;
    let start = lines.line_start(line)?;
    let end = lines
        .line_start(line + 1)
        .unwrap_or(source.text.len() as u32);
    let token = lex(&source.text[start as usize..end as usize], start)
        .find(|token| token.start <= offset && offset < token.end())?;
    let span = Span::new(file, token.start, token.end());
    let word = &source.text[token.range()];
    let documented = keyword_doc(word)
        .filter(|_| token.kind.is_keyword())
        .map(KeywordDoc::markdown);
    let derived = match token.kind {
        TokenKind::KwFov => Some(fov_hover(analysis)),
        TokenKind::KwEyep | TokenKind::KwLookp => Some(distance_hover(analysis)),
        _ => None,
    };
    let markdown = match (documented, derived) {
        (Some(doc), Some(derived)) => format!(
            "{doc}

---

{derived}"
        ),
        (Some(text), None) | (None, Some(text)) => text,
        (None, None) => return argument_hover(analysis, &source.text, file, offset),
    };
    Some(Hover { span, markdown })
}

/// The value of a parenthesised expression written at `text`, with the
/// scene's variables, at frame 0 and whether it varies with time.
fn expression_value(analysis: &Analysis, text: &str) -> Option<String> {
    let mut db = raykit_span::SourceDb::new();
    let probe = format!("define raykit-hover {text}\n");
    let root = db.add(raykit_span::SourceFile::from_text("<hover>", None, probe));
    let preprocessed = raykit_preprocessor::preprocess(
        &mut db,
        root,
        &Default::default(),
        &raykit_preprocessor::NoFiles,
    );
    let parsed = raykit_parser::parse(&preprocessed, &db, root);
    let [item] = &parsed.file.items[..] else {
        return None;
    };
    let raykit_parser::ast::ItemKind::Define { value, .. } = &item.kind else {
        return None;
    };
    let evaluated = analysis.scene.scene.evaluate(value, 0)?;
    let shown = evaluated.value;
    Some(if evaluated.varies {
        format!("= {shown} at frame 0; it varies with time")
    } else {
        format!("= {shown}")
    })
}

/// On a number: which argument of which keyword it is; on a parenthesised
/// expression, also its value.
fn argument_hover(analysis: &Analysis, text: &str, file: FileId, offset: u32) -> Option<Hover> {
    let slot = slots(text)
        .into_iter()
        .find(|slot| slot.start <= offset && offset < slot.end)?;
    let part = match slot.param.numbers {
        1 => String::new(),
        3 => format!(
            " ({})",
            ["x", "y", "z"].get(slot.within).copied().unwrap_or("")
        ),
        n => format!(" ({} of {n})", slot.within + 1),
    };
    let written = &text[slot.start as usize..slot.end as usize];
    let mut markdown = format!("`{}`: {}{part}", slot.keyword.keyword, slot.param.name);
    if written.starts_with('(') {
        if let Some(value) = expression_value(analysis, written) {
            markdown.push_str("\n\n");
            markdown.push_str(&value);
        }
    }
    Some(Hover {
        span: Span::new(file, slot.start, slot.end),
        markdown,
    })
}

fn name_hover(analysis: &Analysis, found: NameAt<'_>) -> Hover {
    let names = &analysis.scene.names;
    let (span, definition) = match found {
        NameAt::Definition(_, definition) => (definition.span, Some(definition)),
        NameAt::Reference(reference) => (
            reference.span,
            reference.definition.map(|id| names.definition(id)),
        ),
    };
    let markdown = match definition {
        Some(definition) => {
            let item = analysis.db.text(definition.item);
            let first_line = item.lines().next().unwrap_or_default();
            let more = if item.lines().nth(1).is_some() {
                " ..."
            } else {
                ""
            };
            format!(
                "{} `{}`\n\n```rayshade\n{first_line}{more}\n```",
                definition.target.kind().noun(),
                definition.name
            )
        }
        None => format!("`{}` is not defined", analysis.db.text(span)),
    };
    Hover { span, markdown }
}

fn fov_hover(analysis: &Analysis) -> String {
    let scene = &analysis.scene.scene;
    let view = scene.view();
    let [x, y] = scene.render.screen.value;
    let mut text = format!(
        "**fov**: horizontal {:.2}°, vertical {:.2}° at {x}x{y} (aspect {:.3})",
        view.hfov, view.vfov, view.aspect_ratio
    );
    if scene.camera.vfov.value.is_none() {
        text.push_str(&format!(
            "\n\nThe vertical field of view is derived: rayshade 4.0 computes {:.2}° (hfov·y/x), \
             which raykit draws; the Guide gives {:.2}° (square pixels)",
            view.vfov_linear, view.vfov_square_pixels
        ));
    }
    text
}

fn distance_hover(analysis: &Analysis) -> String {
    let scene = &analysis.scene.scene;
    let view = scene.view();
    let focal = if scene.camera.focal_distance.value.is_some() {
        "as set by `focaldist`"
    } else {
        "the eye-to-look distance, since `focaldist` is not set"
    };
    format!(
        "eye-to-look distance {:.4}\n\nfocal distance {:.4}: {focal}",
        view.eye_to_look, view.focal_distance
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn fov_shows_both_derived_vfovs() {
        let text = "fov 45\nscreen 640 480\neyep 0 -8 0\n";
        let analysis = analyse(text);
        let hover = hover(&analysis, analysis.root, 1).unwrap();
        assert_eq!(&text[hover.span.range()], "fov");
        assert!(hover.markdown.contains("34.52°"), "{}", hover.markdown);
        assert!(hover.markdown.contains("33.75°"), "{}", hover.markdown);
        let eye = text.find("eyep").unwrap() as u32;
        let hover = super::hover(&analysis, analysis.root, eye).unwrap();
        assert!(
            hover.markdown.contains("eye-to-look distance 8.0000"),
            "{}",
            hover.markdown
        );
    }

    #[test]
    fn parenthesised_expressions_show_their_value() {
        let text = "define k 3\ndefine spin (linear(0, 0, 10, 360))\nsphere (k * 2) 0 0 0 rotate 0 0 1 (spin + 1)\n";
        let analysis = analyse(text);
        // On the `*`: a name would show its definition instead.
        let at = text.find("(k * 2)").unwrap() as u32 + 3;
        let found = hover(&analysis, analysis.root, at).unwrap();
        assert_eq!(found.markdown, "`sphere`: radius\n\n= 6");
        let at = text.find("(spin + 1)").unwrap() as u32;
        let found = hover(&analysis, analysis.root, at).unwrap();
        assert!(
            found
                .markdown
                .ends_with("= 1 at frame 0; it varies with time"),
            "{}",
            found.markdown
        );
    }

    #[test]
    fn names_show_their_definition() {
        let text = "surface red diffuse 1 0 0\nsphere red 1 0 0 0\nsphere blue 1 0 0 0\n";
        let analysis = analyse(text);
        let at = text.find("red 1").unwrap() as u32;
        let hover = hover(&analysis, analysis.root, at).unwrap();
        assert!(
            hover.markdown.starts_with("surface `red`"),
            "{}",
            hover.markdown
        );
        assert!(
            hover.markdown.contains("surface red diffuse 1 0 0"),
            "{}",
            hover.markdown
        );
        let number_at = text.find("1 0 0 0").unwrap() as u32;
        let number = super::hover(&analysis, analysis.root, number_at).unwrap();
        assert_eq!(number.markdown, "`sphere`: radius");
        let centre = super::hover(&analysis, analysis.root, number_at + 4).unwrap();
        assert_eq!(centre.markdown, "`sphere`: centre (y)");
        let keyword = super::hover(&analysis, analysis.root, 1).unwrap();
        assert!(
            keyword
                .markdown
                .starts_with("**surface** — `surface name [components]`"),
            "{}",
            keyword.markdown
        );
    }
}
