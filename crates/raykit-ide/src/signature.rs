//! Signature help and inlay hints: the argument list of the keyword at the
//! cursor, and the parameter names before the numbers that start them.

use raykit_analysis::Analysis;
use raykit_parser::ast::ItemKind;
use raykit_span::{FileId, Span};

use raykit_lexer::tokenize;

use crate::arguments::{slots, Slot};
use crate::keywords::{keyword_doc, KeywordDoc, Param};

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Signature {
    pub keyword: &'static KeywordDoc,
    /// The parameter the cursor is in (an index into `keyword.params`, or
    /// past them into the repeated ones).
    pub active: Option<usize>,
}

impl Signature {
    pub fn params(&self) -> Vec<&'static Param> {
        self.keyword
            .params
            .iter()
            .chain(self.keyword.repeated)
            .collect()
    }
}

/// The signature of the keyword whose numbers the cursor is among, or
/// that the cursor has just written.
pub fn signature_help(analysis: &Analysis, file: FileId, offset: u32) -> Option<Signature> {
    let text = &analysis.db.get(file).text;
    let offset = offset.min(text.len() as u32);
    let all = slots(text);
    let before = all.iter().rev().find(|slot| slot.start <= offset);
    let last_keyword = tokenize(&text[..offset as usize])
        .into_iter()
        .rev()
        .find(|token| token.kind.is_keyword())
        .and_then(|token| Some((token.start, keyword_doc(&text[token.range()])?)));
    match (before, last_keyword) {
        (Some(slot), Some((start, _))) if slot.keyword_start >= start => {
            Some(active_after(slot, offset))
        }
        (_, Some((_, keyword))) if !keyword.params.is_empty() || !keyword.repeated.is_empty() => {
            Some(Signature {
                keyword,
                active: Some(0),
            })
        }
        (Some(slot), _) => Some(active_after(slot, offset)),
        _ => None,
    }
}

fn active_after(slot: &Slot, offset: u32) -> Signature {
    let keyword = slot.keyword;
    // Past the end of the slot: the cursor is on the next number.
    let next = if offset > slot.end {
        slot.index + 1
    } else {
        slot.index
    };
    let params: Vec<&Param> = keyword.params.iter().chain(keyword.repeated).collect();
    let active = keyword
        .param_of_number(next)
        .and_then(|(param, _)| params.iter().position(|p| std::ptr::eq(*p, param)));
    Signature { keyword, active }
}

/// The signature right after a keyword, before any number is written.
pub fn signature_of_keyword(keyword: &str) -> Option<Signature> {
    keyword_doc(keyword).map(|keyword| Signature {
        keyword,
        active: Some(0),
    })
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct InlayHint {
    /// Where the hint stands (before the text there).
    pub offset: u32,
    pub label: String,
    pub kind: InlayKind,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum InlayKind {
    /// A parameter's name before its first number.
    Parameter,
    /// A value raykit worked out: the derived vfov, a variable's value.
    Value,
}

/// The inlay hints of `file` within `range`.
pub fn inlay_hints(analysis: &Analysis, file: FileId, range: Span) -> Vec<InlayHint> {
    let text = &analysis.db.get(file).text;
    let mut hints: Vec<InlayHint> = slots(text)
        .into_iter()
        .filter(|slot| slot.within == 0 && range.start <= slot.start && slot.start <= range.end)
        .map(|slot| InlayHint {
            offset: slot.start,
            label: format!("{}:", slot.param.name),
            kind: InlayKind::Parameter,
        })
        .collect();
    hints.extend(value_hints(analysis, file, range));
    hints.sort_by_key(|hint| hint.offset);
    hints
}

fn value_hints(analysis: &Analysis, file: FileId, range: Span) -> Vec<InlayHint> {
    let scene = &analysis.scene.scene;
    let inside =
        |span: Span| span.file == file && range.start <= span.end && span.start <= range.end;
    let mut hints = Vec::new();
    for item in &analysis.parse.file.items {
        if !inside(item.span) {
            continue;
        }
        match &item.kind {
            ItemKind::Fov { vertical: None, .. } => {
                let view = scene.view();
                hints.push(InlayHint {
                    offset: item.span.end,
                    label: format!(" vfov {:.2}°", view.vfov),
                    kind: InlayKind::Value,
                });
            }
            ItemKind::Define { name, .. } => {
                if let Some(variable) = scene.variables.iter().find(|v| v.span == name.span) {
                    let animated = if variable.value.varies() {
                        " at this frame"
                    } else {
                        ""
                    };
                    hints.push(InlayHint {
                        offset: item.span.end,
                        label: format!(" = {}{animated}", variable.value.value),
                        kind: InlayKind::Value,
                    });
                }
            }
            _ => {}
        }
    }
    hints
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn the_active_parameter_follows_the_cursor() {
        let text = "sphere 1.5 0 0 0\n";
        let analysis = analyse(text);
        let at = |offset: u32| {
            signature_help(&analysis, analysis.root, offset)
                .map(|s| s.params()[s.active.unwrap()].name)
        };
        assert_eq!(at(8), Some("radius"));
        assert_eq!(at(11), Some("centre"));
        assert_eq!(signature_of_keyword("disc").unwrap().params().len(), 3);
        let fresh = "sphere 1 0 0 0\ndisc ";
        let analysis = analyse(fresh);
        let signature = signature_help(&analysis, analysis.root, fresh.len() as u32).unwrap();
        assert_eq!(
            (signature.keyword.keyword, signature.active),
            ("disc", Some(0))
        );
    }

    #[test]
    fn hints_name_parameters_and_show_values() {
        let text = "fov 45\nscreen 640 480\ndefine r (2*3)\nsphere 1.5 0 0 0\n";
        let analysis = analyse(text);
        let whole = Span::new(analysis.root, 0, text.len() as u32);
        let hints = inlay_hints(&analysis, analysis.root, whole);
        let labels: Vec<(usize, &str)> = hints
            .iter()
            .map(|h| (h.offset as usize, h.label.as_str()))
            .collect();
        let sphere = text.find("1.5").unwrap();
        assert!(labels.contains(&(sphere, "radius:")), "{labels:?}");
        assert!(labels.contains(&(sphere + 4, "centre:")), "{labels:?}");
        // rayshade 4.0's hfov·y/x, which raykit draws (square pixels: 34.52°).
        assert!(labels.contains(&(6, " vfov 33.75°")), "{labels:?}");
        assert!(labels.iter().any(|(_, l)| *l == " = 6"), "{labels:?}");
        assert!(
            labels.contains(&(text.find("45").unwrap(), "hfov:")),
            "{labels:?}"
        );
    }
}
