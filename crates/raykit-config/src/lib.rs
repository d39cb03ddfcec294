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
//!
//! [limits]                    # each raises (or lowers) one bound
//! include-depth = 64
//! expansion-tokens = 50000000
//! file-size = 268435456       # bytes
//! nesting-depth = 10000       # objects inside objects; at most 10000
//! max-pixels = 67108864
//! render-time = 600           # seconds
//! ```
//!
//! Unknown keys are errors, so a typo never silently does nothing. Rule
//! names are checked by the linter, which knows them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use raykit_diagnostics::Diagnostic;
use raykit_preprocessor::{Limits, Options as PreprocessOptions};
use raykit_scene::objects::MAX_NESTING;
use raykit_span::{FileId, SourceDb, SourceFile, Span};
use serde::{Deserialize, Deserializer};

pub const FILE_NAME: &str = "raykit.toml";

/// The largest image `raykit render` draws unless told otherwise.
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 26;
/// How long `raykit render` may take unless told otherwise: long enough
/// for any real scene at full quality, short enough that a hostile one
/// cannot hold a machine.
pub const DEFAULT_RENDER_TIME: Duration = Duration::from_secs(600);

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

/// The `[limits]` table: bounds that keep hostile or broken input in
/// check. Unset keys keep their defaults ([`Limits::default`],
/// [`DEFAULT_MAX_PIXELS`], [`DEFAULT_RENDER_TIME`]).
#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct LimitsConfig {
    /// How deep `#include`s may nest.
    pub include_depth: Option<usize>,
    /// How many tokens the preprocessor may put out, macro expansions
    /// included.
    pub expansion_tokens: Option<usize>,
    /// The largest scene or included file read, in bytes.
    #[serde(deserialize_with = "file_size")]
    pub file_size: Option<u64>,
    /// How deep objects may nest (aggregates and instances).
    #[serde(deserialize_with = "nesting_depth")]
    pub nesting_depth: Option<u32>,
    /// The largest image `raykit render` draws, in pixels.
    pub max_pixels: Option<u64>,
    /// How long `raykit render` may take, in seconds.
    #[serde(deserialize_with = "seconds")]
    pub render_time: Option<Duration>,
}

/// Spans are 32-bit byte offsets, so no file can be larger than this.
const LARGEST_FILE: u64 = u32::MAX as u64;

fn file_size<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<u64>, D::Error> {
    let bytes = u64::deserialize(deserializer)?;
    if bytes > LARGEST_FILE {
        return Err(serde::de::Error::custom(format!(
            "file-size is at most {LARGEST_FILE} bytes (4 GiB): raykit counts a file's bytes in 32 bits"
        )));
    }
    Ok(Some(bytes))
}

fn nesting_depth<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<u32>, D::Error> {
    let depth = u32::deserialize(deserializer)?;
    if depth == 0 || depth > MAX_NESTING {
        return Err(serde::de::Error::custom(format!(
            "nesting-depth is from 1 to {MAX_NESTING}: raykit's tools walk the object tree recursively"
        )));
    }
    Ok(Some(depth))
}

fn seconds<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<Duration>, D::Error> {
    /// TOML keeps integers and floats apart; a time may be written either way.
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Seconds {
        Whole(u64),
        Fraction(f64),
    }
    let duration = match Seconds::deserialize(deserializer)? {
        Seconds::Whole(seconds) => Ok(Duration::from_secs(seconds)),
        Seconds::Fraction(seconds) => Duration::try_from_secs_f64(seconds),
    };
    match duration {
        Ok(duration) if !duration.is_zero() => Ok(Some(duration)),
        _ => Err(serde::de::Error::custom(
            "render-time is a positive number of seconds",
        )),
    }
}

#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct Config {
    pub preprocessor: PreprocessorConfig,
    pub lint: LintConfig,
    pub format: FormatConfig,
    pub limits: LimitsConfig,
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

    /// The preprocessor's limits: the defaults, with `[limits]` over them.
    pub fn preprocess_limits(&self) -> Limits {
        let set = &self.config.limits;
        let defaults = Limits::default();
        Limits {
            max_include_depth: set.include_depth.unwrap_or(defaults.max_include_depth),
            max_expanded_tokens: set.expansion_tokens.unwrap_or(defaults.max_expanded_tokens),
            max_file_size: set.file_size.unwrap_or(defaults.max_file_size),
            ..defaults
        }
    }

    /// Everything the preprocessor takes from this file: include
    /// directories, defines and limits.
    pub fn preprocess_options(&self) -> PreprocessOptions {
        PreprocessOptions {
            defines: self.defines(),
            include_dirs: self.include_dirs(),
            limits: self.preprocess_limits(),
        }
    }

    /// How deep objects may nest.
    pub fn nesting_depth(&self) -> u32 {
        self.config.limits.nesting_depth.unwrap_or(MAX_NESTING)
    }

    /// The largest image `raykit render` draws.
    pub fn max_pixels(&self) -> u64 {
        self.config.limits.max_pixels.unwrap_or(DEFAULT_MAX_PIXELS)
    }

    /// How long `raykit render` may take.
    pub fn render_time(&self) -> Duration {
        self.config
            .limits
            .render_time
            .unwrap_or(DEFAULT_RENDER_TIME)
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
[limits]
include-depth = 200
expansion-tokens = 1000
file-size = 4096
nesting-depth = 50
max-pixels = 100
render-time = 2.5
"#,
            FileId(0),
        )
        .unwrap();
        assert_eq!(config.preprocessor.include_dirs, vec![PathBuf::from("lib")]);
        assert_eq!(config.lint.ignore, vec!["unused-surface".to_owned()]);
        assert_eq!(config.lint.severity["default-eye"], "warning");
        assert_eq!(config.format.indent_width, Some(2));
        assert_eq!(config.format.use_tabs, Some(true));
        let loaded = LoadedConfig { config, path: None };
        let limits = loaded.preprocess_limits();
        assert_eq!(limits.max_include_depth, 200);
        assert_eq!(limits.max_expanded_tokens, 1000);
        assert_eq!(limits.max_file_size, 4096);
        assert_eq!(
            limits.max_expansion_depth,
            Limits::default().max_expansion_depth
        );
        assert_eq!(loaded.max_pixels(), 100);
        assert_eq!(loaded.render_time(), Duration::from_millis(2500));
        assert_eq!(loaded.nesting_depth(), 50);
    }

    #[test]
    fn limits_default_when_unset() {
        let loaded = LoadedConfig::default();
        assert_eq!(loaded.preprocess_limits(), Limits::default());
        assert_eq!(loaded.max_pixels(), DEFAULT_MAX_PIXELS);
        assert_eq!(loaded.render_time(), DEFAULT_RENDER_TIME);
        assert_eq!(loaded.nesting_depth(), MAX_NESTING);
        let whole = parse("[limits]\nrender-time = 30\n", FileId(0)).unwrap();
        assert_eq!(whole.limits.render_time, Some(Duration::from_secs(30)));
    }

    #[test]
    fn out_of_range_limits_are_errors_at_the_value() {
        for (text, value, said) in [
            (
                "[limits]\nrender-time = 0\n",
                "0",
                "positive number of seconds",
            ),
            (
                "[limits]\nrender-time = -1.5\n",
                "-1.5",
                "positive number of seconds",
            ),
            (
                "[limits]\nfile-size = 5000000000\n",
                "5000000000",
                "at most 4294967295",
            ),
            ("[limits]\ninclude-depth = -1\n", "-1", ""),
            (
                "[limits]\nnesting-depth = 20000\n",
                "20000",
                "from 1 to 10000",
            ),
        ] {
            let error = parse(text, FileId(0)).unwrap_err();
            assert_eq!(&text[error.span.range()], value, "{text}");
            assert!(error.message.contains(said), "{}", error.message);
        }
        let unknown = "[limits]\nnesting = 3\n";
        let error = parse(unknown, FileId(0)).unwrap_err();
        assert_eq!(&unknown[error.span.range()], "nesting");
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
