//! Names the builder has resolved: those never used, and those that read
//! like a subtraction. Undefined names, uses before the definition and
//! duplicates are the builder's findings (see [`crate::rules`]).

use raykit_diagnostics::{Diagnostic, Edit, Fix, Severity};
use raykit_scene::{NameKind, Target};

use crate::Context;

pub(crate) fn check(cx: &mut Context<'_>) {
    unused(cx);
    hyphen_in_name(cx);
}

fn unused_rule(kind: NameKind) -> &'static str {
    match kind {
        NameKind::Surface => "unused-surface",
        NameKind::Object => "unused-object",
        NameKind::Variable => "unused-variable",
    }
}

fn unused(cx: &mut Context<'_>) {
    if ![NameKind::Surface, NameKind::Object, NameKind::Variable]
        .into_iter()
        .any(|kind| cx.runs(unused_rule(kind)))
    {
        return;
    }
    // A file that draws nothing is a library of definitions, meant to be
    // included (`glass.def.ray`): its names are for the includer.
    if !cx.has_objects() {
        return;
    }
    let names = &cx.analysis.scene.names;
    let db = &cx.analysis.db;
    let root = cx.root();
    // A name used above its definition is reported as such; saying the
    // definition is unused as well would be noise.
    let used_too_early: Vec<(NameKind, &str)> = names
        .references
        .iter()
        .filter(|reference| reference.definition.is_none())
        .map(|reference| (reference.kind, db.text(reference.span)))
        .collect();
    // Nor when an undefined name's did-you-mean fix offers it: the
    // definition is what that use meant.
    let suggested: Vec<&str> = cx
        .analysis
        .scene
        .diagnostics
        .iter()
        .filter(|d| d.code == "undefined-name")
        .flat_map(|d| &d.fixes)
        .flat_map(|fix| &fix.edits)
        .map(|edit| edit.replacement.as_str())
        .collect();
    let mut findings = Vec::new();
    for (_, definition) in names.unused() {
        let kind = definition.target.kind();
        // Libraries define more than any one scene uses.
        if definition.span.file != root || !cx.runs(unused_rule(kind)) {
            continue;
        }
        if used_too_early.contains(&(kind, &*definition.name))
            || suggested.contains(&&*definition.name)
        {
            continue;
        }
        let what = match definition.target {
            Target::Object(_) => "is never instantiated",
            Target::Surface(_) | Target::Variable(_) => "is never used",
        };
        findings.push(
            Diagnostic::warning(
                unused_rule(kind),
                definition.span,
                format!("{} `{}` {what}", kind.noun(), definition.name),
            )
            .with_fix(Fix {
                title: format!("remove the definition of `{}`", definition.name),
                edits: vec![Edit {
                    span: definition.item,
                    replacement: String::new(),
                }],
                // The definition may be meant for a later edit.
                safe: false,
            }),
        );
    }
    for finding in findings {
        cx.report(finding);
    }
}

fn hyphen_in_name(cx: &mut Context<'_>) {
    if !cx.runs("hyphen-in-name") {
        return;
    }
    let db = &cx.analysis.db;
    let findings: Vec<Diagnostic> = cx
        .analysis
        .scene
        .names
        .references
        .iter()
        .filter(|reference| reference.kind == NameKind::Variable)
        .filter_map(|reference| {
            let name = db.text(reference.span);
            let (before, after) = name.split_once('-')?;
            Some(
                Diagnostic::new(
                    Severity::Hint,
                    "hyphen-in-name",
                    reference.span,
                    format!("`{name}` is one name, not `{before} - {after}`"),
                )
                .with_note("names may contain `-`; write spaces around an operator meant as one"),
            )
        })
        .collect();
    for finding in findings {
        cx.report(finding);
    }
}
