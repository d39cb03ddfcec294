//! Code actions: the fixes findings carry, a definition for a surface that
//! has none, and all safe fixes at once.

use raykit_analysis::Analysis;
use raykit_diagnostics::{Diagnostic, Edit};
use raykit_scene::names::NameKind;
use raykit_span::Span;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ActionKind {
    QuickFix,
    FixAll,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Action<'a> {
    pub title: String,
    pub kind: ActionKind,
    pub edits: Vec<Edit>,
    /// The finding it resolves.
    pub resolves: Option<&'a Diagnostic>,
    pub preferred: bool,
}

fn overlaps(a: Span, b: Span) -> bool {
    a.file == b.file && a.start <= b.end && b.start <= a.end
}

/// The quick fixes for the findings that touch `range`.
pub fn quick_fixes<'a>(
    analysis: &Analysis,
    findings: &'a [Diagnostic],
    range: Span,
) -> Vec<Action<'a>> {
    let mut actions: Vec<Action<'a>> = findings
        .iter()
        .filter(|finding| overlaps(finding.span, range))
        .flat_map(|finding| {
            finding.fixes.iter().map(move |fix| Action {
                title: fix.title.clone(),
                kind: ActionKind::QuickFix,
                edits: fix.edits.clone(),
                resolves: Some(finding),
                preferred: fix.safe,
            })
        })
        .collect();
    actions.extend(define_surfaces(analysis, findings, range));
    actions
}

/// "Define surface `x`" for each use in `range` of a surface never defined:
/// a definition just before the top-level item that first needs it.
fn define_surfaces<'a>(
    analysis: &Analysis,
    findings: &'a [Diagnostic],
    range: Span,
) -> Vec<Action<'a>> {
    let mut actions = Vec::new();
    for reference in &analysis.scene.names.references {
        if reference.kind != NameKind::Surface
            || reference.definition.is_some()
            || !overlaps(reference.span, range)
        {
            continue;
        }
        let name = analysis.db.text(reference.span);
        let defined_later = analysis
            .scene
            .names
            .definitions
            .iter()
            .any(|d| d.target.kind() == NameKind::Surface && &*d.name == name);
        let Some(item) = analysis
            .parse
            .file
            .items
            .iter()
            .find(|item| overlaps(item.span, reference.span))
        else {
            continue;
        };
        if defined_later
            || actions
                .iter()
                .any(|a: &Action<'_>| a.title.contains(&format!("`{name}`")))
        {
            continue;
        }
        let at = Span::new(item.span.file, item.span.start, item.span.start);
        actions.push(Action {
            title: format!("Define surface `{name}`"),
            kind: ActionKind::QuickFix,
            edits: vec![Edit {
                span: at,
                replacement: format!("surface {name} diffuse .8 .8 .8\n"),
            }],
            resolves: findings.iter().find(|f| f.span == reference.span),
            preferred: false,
        });
    }
    actions
}

/// Every safe fix in `findings` that does not overlap an earlier one, as
/// one action.
pub fn fix_all<'a>(findings: &'a [Diagnostic]) -> Option<Action<'a>> {
    let mut edits: Vec<Edit> = Vec::new();
    for fix in findings
        .iter()
        .flat_map(|f| &f.fixes)
        .filter(|fix| fix.safe)
    {
        if fix
            .edits
            .iter()
            .all(|e| !edits.iter().any(|taken| overlaps(taken.span, e.span)))
        {
            edits.extend(fix.edits.iter().cloned());
        }
    }
    (!edits.is_empty()).then(|| Action {
        title: "Apply every safe raykit fix".to_owned(),
        kind: ActionKind::FixAll,
        edits,
        resolves: None,
        preferred: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn undefined_surfaces_get_a_definition() {
        let text = "light 1 point 0 0 5\nsphere shiny 1 0 0 0\n";
        let analysis = analyse(text);
        let findings = analysis
            .diagnostics()
            .into_iter()
            .cloned()
            .collect::<Vec<_>>();
        let at = text.find("shiny").unwrap() as u32;
        let actions = quick_fixes(&analysis, &findings, Span::new(analysis.root, at, at + 5));
        let define = actions
            .iter()
            .find(|a| a.title == "Define surface `shiny`")
            .expect("{actions:?}");
        assert_eq!(
            define.edits[0].span.start as usize,
            text.find("sphere").unwrap()
        );
        assert_eq!(
            define.edits[0].replacement,
            "surface shiny diffuse .8 .8 .8\n"
        );
    }

    #[test]
    fn fix_all_takes_every_safe_fix_once() {
        use raykit_diagnostics::Fix;
        use raykit_span::FileId;
        let edit = |start, end, text: &str| Edit {
            span: Span::new(FileId(0), start, end),
            replacement: text.to_owned(),
        };
        let with_fix = |safe, edits| {
            Diagnostic::warning("x", Span::new(FileId(0), 0, 1), "m").with_fix(Fix {
                title: "t".to_owned(),
                edits,
                safe,
            })
        };
        let findings = vec![
            with_fix(true, vec![edit(0, 4, "a")]),
            with_fix(true, vec![edit(2, 6, "overlaps the first")]),
            with_fix(false, vec![edit(10, 12, "not safe")]),
            with_fix(true, vec![edit(20, 22, "b")]),
        ];
        let all = fix_all(&findings).unwrap();
        let texts: Vec<&str> = all.edits.iter().map(|e| e.replacement.as_str()).collect();
        assert_eq!(texts, vec!["a", "b"]);
        assert!(fix_all(&findings[2..3]).is_none());
    }
}
