//! `raykit.toml`: one file configures every tool. It is found by walking up
//! from the scene being checked, so a project's scenes share one file.
//! Paths in it are relative to the file's own folder.
//!
//! ```toml
//! [preprocessor]
//! include-dirs = ["lib"]
//! defines = ["IMAGEFILE=textures/brick.img", "DEBUG"]
//!
//! [lint]
//! select = ["all"]            # rule names or codes; "all" is the default
//! ignore = ["unused-surface"]
//! severity = { default-eye = "warning" }
//! per-path-ignores = { "legacy/*.ray" = ["undefined-name"] }
//!
//! [format]
//! indent-width = 4
//! use-tabs = false
//! ```
//!
//! Unknown keys are errors, so a typo never silently does nothing. Rule
//! names are checked by the linter, which knows them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use raykit_diagnostics::Diagnostic;
use raykit_span::{FileId, SourceDb, SourceFile, Span};
use serde::Deserialize;

pub const FILE_NAME: &str = "raykit.toml";

#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct PreprocessorConfig {
    /// Searched for `#include` files, after the including file's folder.
    pub include_dirs: Vec<PathBuf>,
    /// `NAME` or `NAME=VALUE`, as cpp's `-D`.
    pub defines: Vec<String>,
}

#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct LintConfig {
    /// Rules to run, by name or code; empty means all.
    pub select: Vec<String>,
    /// Rules not to run.
    pub ignore: Vec<String>,
    /// Severity overrides: rule name or code to `error`, `warning`, `info`
    /// or `hint`.
    pub severity: BTreeMap<String, String>,
    /// Glob (relative to the config file) to rules not run on matching files.
    pub per_path_ignores: BTreeMap<String, Vec<String>>,
}

#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct FormatConfig {
    pub indent_width: Option<u8>,
    pub use_tabs: Option<bool>,
}

#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct Config {
    pub preprocessor: PreprocessorConfig,
    pub lint: LintConfig,
    pub format: FormatConfig,
}

/// A configuration and where it came from.
#[derive(Clone, Debug, Default)]
pub struct LoadedConfig {
    pub config: Config,
    /// The `raykit.toml` read; `None` when there was none (all defaults).
    pub path: Option<PathBuf>,
}

impl LoadedConfig {
    /// The folder that relative paths in the file are relative to.
    pub fn base_dir(&self) -> Option<&Path> {
        self.path.as_deref().and_then(Path::parent)
    }

    /// The `[preprocessor]` defines, split as [`parse_define`] does.
    pub fn defines(&self) -> Vec<(String, Option<String>)> {
        self.config
            .preprocessor
            .defines
            .iter()
            .map(|d| parse_define(d))
            .collect()
    }

    /// The include directories, made absolute against the config's folder.
    pub fn include_dirs(&self) -> Vec<PathBuf> {
        let base = self.base_dir().unwrap_or_else(|| Path::new(""));
        self.config
            .preprocessor
            .include_dirs
            .iter()
            .map(|dir| base.join(dir))
            .collect()
    }
}

/// `NAME` or `NAME=VALUE`, as cpp's `-D`, split into the name and the value.
pub fn parse_define(define: &str) -> (String, Option<String>) {
    match define.split_once('=') {
        Some((name, value)) => (name.to_owned(), Some(value.to_owned())),
        None => (define.to_owned(), None),
    }
}

/// The nearest `raykit.toml` in `start` or a folder above it.
pub fn find(start: &Path) -> Option<PathBuf> {
    let start = if start.is_file() {
        start.parent()?
    } else {
        start
    };
    start
        .ancestors()
        .map(|dir| dir.join(FILE_NAME))
        .find(|candidate| candidate.is_file())
}

/// Parses the text of a `raykit.toml`. An error is a diagnostic in `file`
/// (which must hold `text`) with the span of the offending key or value.
pub fn parse(text: &str, file: FileId) -> Result<Config, Box<Diagnostic>> {
    toml::from_str(text).map_err(|err| {
        let range = err.span().unwrap_or(0..0);
        Box::new(Diagnostic::error(
            "invalid-config",
            Span::new(file, range.start as u32, range.end as u32),
            format!("{FILE_NAME}: {}", err.message()),
        ))
    })
}

/// Why a configuration could not be had.
#[derive(Debug)]
pub enum ConfigError {
    Unreadable {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The file's text is in `db` at the diagnostic's span.
    Invalid {
        db: SourceDb,
        diagnostic: Box<Diagnostic>,
    },
}

/// Finds and reads the configuration for a scene at `start` (a file or a
/// folder). No file means the defaults.
pub fn load_for(start: &Path) -> Result<LoadedConfig, ConfigError> {
    let Some(path) = find(start) else {
        return Ok(LoadedConfig::default());
    };
    load(&path)
}

/// Reads the configuration at `path`.
pub fn load(path: &Path) -> Result<LoadedConfig, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Unreadable {
        path: path.to_path_buf(),
        error,
    })?;
    let mut db = SourceDb::new();
    let file = db.add(SourceFile::from_text(
        path.display().to_string(),
        Some(path.to_path_buf()),
        text.as_str(),
    ));
    match parse(&text, file) {
        Ok(config) => Ok(LoadedConfig {
            config,
            path: Some(path.to_path_buf()),
        }),
        Err(diagnostic) => Err(ConfigError::Invalid { db, diagnostic }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_every_section() {
        let config = parse(
            r#"
[preprocessor]
include-dirs = ["lib"]
defines = ["A=1", "B"]
[lint]
select = ["all"]
ignore = ["unused-surface"]
severity = { default-eye = "warning" }
per-path-ignores = { "legacy/*.ray" = ["undefined-name"] }
[format]
indent-width = 2
use-tabs = true
"#,
            FileId(0),
        )
        .unwrap();
        assert_eq!(config.preprocessor.include_dirs, vec![PathBuf::from("lib")]);
        assert_eq!(config.lint.ignore, vec!["unused-surface".to_owned()]);
        assert_eq!(config.lint.severity["default-eye"], "warning");
        assert_eq!(config.format.indent_width, Some(2));
        assert_eq!(config.format.use_tabs, Some(true));
    }

    #[test]
    fn unknown_keys_are_errors_with_a_span() {
        let text = "[lint]\nselekt = [\"x\"]\n";
        let error = parse(text, FileId(0)).unwrap_err();
        assert_eq!(error.code, "invalid-config");
        assert_eq!(&text[error.span.range()], "selekt");
        assert!(error.message.contains("selekt"), "{}", error.message);
    }

    #[test]
    fn found_from_the_scene_upward() {
        let dir = tempfile::tempdir().unwrap();
        let nested = dir.path().join("a/b");
        std::fs::create_dir_all(&nested).unwrap();
        std::fs::write(dir.path().join(FILE_NAME), "[format]\nindent-width = 8\n").unwrap();
        let scene = nested.join("s.ray");
        std::fs::write(&scene, "").unwrap();
        let loaded = load_for(&scene).unwrap();
        assert_eq!(
            loaded.path.as_deref(),
            Some(dir.path().join(FILE_NAME).as_path())
        );
        assert_eq!(loaded.config.format.indent_width, Some(8));
        let none = tempfile::tempdir().unwrap();
        assert!(load_for(none.path()).unwrap().path.is_none() || find(none.path()).is_some());
    }
}
