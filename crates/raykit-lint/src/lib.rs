//! The linter: one rule engine for `raykit check` and the language server.
//!
//! [`lint`] takes an [`Analysis`] and returns every finding for the file:
//! the preprocessor's, the parser's and the scene builder's, and the rules
//! checked here on the finished scene. Findings of registered rules
//! ([`rules::RULES`]) then go through the configuration: a rule not
//! selected or ignored for the file is dropped, a severity override
//! applies, and a `/* raykit: allow(rule-name) */` comment on the line
//! above silences it. Findings that are not rules (syntax errors, an
//! include cycle) always stand.

mod allow;
mod camera;
mod files;
mod geometry;
mod lights;
mod names;
pub mod rules;
mod settings;
mod surfaces;

use raykit_analysis::Analysis;
use raykit_diagnostics::Diagnostic;
use raykit_scene::Scene;
use raykit_span::FileId;

pub use rules::{Category, Found, Rule, RULES};
pub use settings::{ConfigProblem, LintSettings};

/// What every check reads, and where it writes.
pub(crate) struct Context<'a> {
    pub analysis: &'a Analysis,
    pub scene: &'a Scene,
    pub settings: &'a LintSettings,
    pub enabled: &'a [bool],
    pub findings: Vec<Diagnostic>,
}

impl Context<'_> {
    /// Whether `rule` runs: checks skip their work when it does not.
    pub fn runs(&self, rule: &str) -> bool {
        rules::index_of(rule).is_some_and(|index| self.enabled[index])
    }

    pub fn report(&mut self, diagnostic: Diagnostic) {
        debug_assert!(
            rules::by_name(diagnostic.code).is_some_and(|rule| rule.found == Found::Lint),
            "`{}` is not a linter rule",
            diagnostic.code
        );
        self.findings.push(diagnostic);
    }

    pub fn root(&self) -> FileId {
        self.analysis.root
    }

    /// Whether the scene draws anything at all.
    pub fn has_objects(&self) -> bool {
        match &self.scene.node(self.scene.world).kind {
            raykit_scene::NodeKind::Aggregate(world) => !world.children.is_empty(),
            _ => true,
        }
    }
}

/// Every finding for the analysed file, configured by `settings`, in file
/// and position order.
pub fn lint(analysis: &Analysis, settings: &LintSettings) -> Vec<Diagnostic> {
    let root_path = analysis.db.get(analysis.root).path.as_deref();
    let enabled = settings.enabled_for(root_path);
    let mut context = Context {
        analysis,
        scene: &analysis.scene.scene,
        settings,
        enabled: &enabled,
        findings: Vec::new(),
    };
    camera::check(&mut context);
    names::check(&mut context);
    geometry::check(&mut context);
    lights::check(&mut context);
    surfaces::check(&mut context);
    files::check(&mut context);
    let linted = context.findings;

    let mut allowed = allow::AllowComments::default();
    let mut all: Vec<Diagnostic> = analysis
        .diagnostics()
        .into_iter()
        .cloned()
        .chain(linted)
        .filter_map(|mut diagnostic| {
            if let Some(index) = rules::index_of(diagnostic.code) {
                if !enabled[index] || allowed.allows(&analysis.db, &diagnostic) {
                    return None;
                }
                if let Some(severity) = settings.severity_override(index) {
                    diagnostic.severity = severity;
                }
            }
            Some(placed_in_its_includes(analysis, diagnostic))
        })
        .collect();
    let root = analysis.root;
    all.sort_by_key(|d| (d.span.file != root, d.span.file, d.span.start));
    all
}

/// A finding in an included file says how that file was included, as the
/// preprocessor's own findings do.
fn placed_in_its_includes(analysis: &Analysis, diagnostic: Diagnostic) -> Diagnostic {
    let file = diagnostic.span.file;
    let placed = diagnostic
        .related
        .iter()
        .any(|label| label.message == "included here");
    if file == analysis.root || placed {
        return diagnostic;
    }
    let chain = analysis.preprocessed.include_chain(file);
    raykit_preprocessor::with_include_chain(&analysis.db, diagnostic, &chain)
}

/// A number as a scene would write it: no trailing zeros, at most four
/// decimals.
pub(crate) fn number(value: f64) -> String {
    let text = format!("{value:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

pub(crate) fn vector(value: glam::DVec3) -> String {
    format!(
        "{} {} {}",
        number(value.x),
        number(value.y),
        number(value.z)
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_read_as_written() {
        assert_eq!(super::number(1.0), "1");
        assert_eq!(super::number(34.5158), "34.5158");
        assert_eq!(super::number(-0.00001), "0");
        assert_eq!(super::number(0.25), "0.25");
    }
}
