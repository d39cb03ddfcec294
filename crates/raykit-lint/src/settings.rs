//! What to run and how loud: the `[lint]` table of `raykit.toml`, checked
//! against the registry.

use std::path::{Path, PathBuf};

use raykit_config::{LintConfig, LoadedConfig};
use raykit_diagnostics::Severity;

use crate::rules::{self, RULES};

/// Rules whose findings are shown, severity overrides and where to look
/// for the files a scene reads.
#[derive(Clone, Debug)]
pub struct LintSettings {
    enabled: Vec<bool>,
    severity: Vec<Option<Severity>>,
    per_path_ignores: Vec<(glob::Pattern, Vec<usize>)>,
    /// The folder per-path globs are relative to.
    base_dir: Option<PathBuf>,
    /// Searched (after the scene's own folder) for heightfields, images
    /// and colormaps, as for `#include`.
    pub include_dirs: Vec<PathBuf>,
    /// The largest image `raykit render` draws.
    pub max_pixels: u64,
}

impl Default for LintSettings {
    fn default() -> Self {
        LintSettings {
            enabled: vec![true; RULES.len()],
            severity: vec![None; RULES.len()],
            per_path_ignores: Vec::new(),
            base_dir: None,
            include_dirs: Vec::new(),
            max_pixels: raykit_config::DEFAULT_MAX_PIXELS,
        }
    }
}

/// A mistake in the `[lint]` table: an unknown rule, severity or glob.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct ConfigProblem {
    pub message: String,
}

impl LintSettings {
    /// The settings a loaded `raykit.toml` asks for. Every unknown name is
    /// reported, not only the first.
    pub fn from_config(loaded: &LoadedConfig) -> Result<Self, Vec<ConfigProblem>> {
        let mut settings = Self::from_lint_config(&loaded.config.lint)?;
        settings.base_dir = loaded.base_dir().map(Path::to_path_buf);
        settings.include_dirs = loaded.include_dirs();
        settings.max_pixels = loaded.max_pixels();
        Ok(settings)
    }

    pub fn from_lint_config(config: &LintConfig) -> Result<Self, Vec<ConfigProblem>> {
        let mut problems = Vec::new();
        let rules_named = |names: &[String], key: &str, problems: &mut Vec<ConfigProblem>| {
            let mut found = Vec::new();
            for name in names {
                if name == "all" {
                    found.extend(0..RULES.len());
                    continue;
                }
                match rule_index(name) {
                    Some(index) => found.push(index),
                    None => problems.push(unknown_rule(name, key)),
                }
            }
            found
        };
        let mut settings = LintSettings::default();
        if !config.select.is_empty() {
            settings.enabled = vec![false; RULES.len()];
            for index in rules_named(&config.select, "select", &mut problems) {
                settings.enabled[index] = true;
            }
        }
        for index in rules_named(&config.ignore, "ignore", &mut problems) {
            settings.enabled[index] = false;
        }
        for (glob, names) in &config.per_path_ignores {
            let indices = rules_named(names, "per-path-ignores", &mut problems);
            match glob::Pattern::new(glob) {
                Ok(pattern) => settings.per_path_ignores.push((pattern, indices)),
                Err(err) => problems.push(ConfigProblem {
                    message: format!("[lint] per-path-ignores: `{glob}` is not a glob: {err}"),
                }),
            }
        }
        for (name, level) in &config.severity {
            let Some(index) = rule_index(name) else {
                problems.push(unknown_rule(name, "severity"));
                continue;
            };
            match parse_severity(level) {
                Some(severity) => settings.severity[index] = Some(severity),
                None => problems.push(ConfigProblem {
                    message: format!(
                        "[lint] severity: `{level}` (for `{name}`) is not one of error, warning, info, hint"
                    ),
                }),
            }
        }
        if problems.is_empty() {
            Ok(settings)
        } else {
            Err(problems)
        }
    }

    /// Which rules run on the file at `path` (per-path ignores applied).
    pub(crate) fn enabled_for(&self, path: Option<&Path>) -> Vec<bool> {
        let mut enabled = self.enabled.clone();
        let Some(path) = path else {
            return enabled;
        };
        let relative = match &self.base_dir {
            Some(base) => path.strip_prefix(base).unwrap_or(path),
            None => path,
        };
        for (pattern, indices) in &self.per_path_ignores {
            if pattern.matches_path(relative) {
                for &index in indices {
                    enabled[index] = false;
                }
            }
        }
        enabled
    }

    pub(crate) fn severity_override(&self, index: usize) -> Option<Severity> {
        self.severity[index]
    }
}

fn rule_index(name_or_code: &str) -> Option<usize> {
    rules::find(name_or_code).and_then(|rule| rules::index_of(rule.name))
}

fn unknown_rule(name: &str, key: &str) -> ConfigProblem {
    let suggestion = RULES
        .iter()
        .map(|rule| rule.name)
        .find(|candidate| candidate.contains(name) || name.contains(candidate));
    let hint = match suggestion {
        Some(candidate) => format!(" (did you mean `{candidate}`?)"),
        None => " (`raykit rule --all` lists them)".to_owned(),
    };
    ConfigProblem {
        message: format!("[lint] {key}: no rule named `{name}`{hint}"),
    }
}

fn parse_severity(level: &str) -> Option<Severity> {
    [
        Severity::Error,
        Severity::Warning,
        Severity::Info,
        Severity::Hint,
    ]
    .into_iter()
    .find(|severity| severity.as_str() == level)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_are_all_reported() {
        let config = LintConfig {
            ignore: vec!["unused-surfce".into(), "RK204".into()],
            severity: [("nope".to_owned(), "warning".to_owned())].into(),
            ..LintConfig::default()
        };
        let problems = LintSettings::from_lint_config(&config).unwrap_err();
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].message.contains("`unused-surfce`"));
        assert!(problems[1].message.contains("`nope`"));
    }

    #[test]
    fn select_ignore_and_per_path() {
        let config = LintConfig {
            select: vec!["unused-surface".into(), "RK205".into()],
            ignore: vec!["unused-object".into()],
            per_path_ignores: [("legacy/*.ray".to_owned(), vec!["unused-surface".into()])].into(),
            ..LintConfig::default()
        };
        let mut settings = LintSettings::from_lint_config(&config).unwrap();
        settings.base_dir = Some(PathBuf::from("/p"));
        let surface = rules::index_of("unused-surface").unwrap();
        let object = rules::index_of("unused-object").unwrap();
        let enabled = settings.enabled_for(Some(Path::new("/p/new.ray")));
        assert!(enabled[surface] && !enabled[object]);
        assert!(!settings.enabled_for(Some(Path::new("/p/legacy/old.ray")))[surface]);
        assert_eq!(enabled.iter().filter(|on| **on).count(), 1);
    }
}
