//! The settings layer, in the spirit of ruff's workspace crate: the one
//! place that finds the `raykit.toml` for a scene, reads it once, lays the
//! command line's or the editor's overrides over it, and hands out the
//! options of each tool. `raykit check`, `fmt` and `render` and the
//! language server take their options from here and nowhere else, so a
//! setting means the same in all of them.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use raykit_analysis::AnalysisOptions;
use raykit_config::{ConfigError, LoadedConfig};
use raykit_diagnostics::Renderer;
use raykit_fmt::FormatOptions;
use raykit_lint::LintSettings;
use raykit_scene::{Convention, DataSearch};

/// What the command line or the editor lays over `raykit.toml`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Searched after the file's, as cpp reads `-I` after its own.
    pub include_dirs: Vec<PathBuf>,
    /// `NAME` or `NAME=VALUE`, defined after the file's.
    pub defines: Vec<String>,
    /// The frame animated values are evaluated at.
    pub frame: Option<u32>,
    pub convention: Option<Convention>,
}

/// Everything one `raykit.toml` (or its absence) and the overrides decide.
#[derive(Clone, Debug)]
pub struct Settings {
    pub config: LoadedConfig,
    /// How to read and build a scene (the syntax tree kept, as an editor
    /// needs it; a one-shot check turns `keep_syntax` off).
    pub analysis: AnalysisOptions,
    pub lint: LintSettings,
    /// What is wrong in the file's `[lint]` table, one message each, with
    /// the file's name; `lint` is then the default rules.
    pub lint_problems: Vec<String>,
    /// The file's `[format]`; see [`Settings::format_with`] for an editor's.
    pub format: FormatOptions,
}

impl Settings {
    pub fn new(config: LoadedConfig, overrides: &Overrides) -> Settings {
        let mut analysis = AnalysisOptions {
            preprocess: config.preprocess_options(),
            ..AnalysisOptions::default()
        };
        let preprocess = &mut analysis.preprocess;
        preprocess
            .include_dirs
            .extend(overrides.include_dirs.iter().cloned());
        preprocess.defines.extend(
            overrides
                .defines
                .iter()
                .map(|define| raykit_config::parse_define(define)),
        );
        analysis.build.max_nesting = config.nesting_depth();
        if let Some(frame) = overrides.frame {
            analysis.build.frame = frame;
        }
        if let Some(convention) = overrides.convention {
            analysis.build.convention = convention;
        }
        let (mut lint, lint_problems) = match LintSettings::from_config(&config) {
            Ok(lint) => (lint, Vec::new()),
            Err(problems) => {
                let prefix = config
                    .path
                    .as_ref()
                    .map_or_else(String::new, |path| format!("{}: ", path.display()));
                let messages = problems
                    .into_iter()
                    .map(|problem| format!("{prefix}{}", problem.message))
                    .collect();
                (LintSettings::default(), messages)
            }
        };
        // Data files are looked for where includes are: the file's
        // folders and the overrides' both.
        lint.include_dirs = analysis.preprocess.include_dirs.clone();
        lint.max_pixels = config.max_pixels();
        let format = FormatOptions::from_config(&config.config.format);
        Settings {
            config,
            analysis,
            lint,
            lint_problems,
            format,
        }
    }

    /// Where the data files (images, heightfields, colormaps) of the scene
    /// at `scene` are looked for: by the linter, the renderer and the
    /// language server's read policy alike.
    pub fn data_search(&self, scene: Option<&Path>) -> DataSearch {
        DataSearch::new(scene, &self.analysis.preprocess.include_dirs)
    }

    /// The format options, with an editor's own where `raykit.toml` has
    /// no `[format]` of its own to say.
    pub fn format_with(&self, editor: Option<FormatOptions>) -> FormatOptions {
        let format = &self.config.config.format;
        let file_speaks = format.use_tabs.is_some() || format.indent_width.is_some();
        match editor {
            Some(editor) if !file_speaks => editor,
            _ => self.format.clone(),
        }
    }

    /// The largest image `raykit render` and the preview draw.
    pub fn max_pixels(&self) -> u64 {
        self.config.max_pixels()
    }

    /// How long `raykit render` may take.
    pub fn render_time(&self) -> Duration {
        self.config.render_time()
    }
}

/// The settings for one `raykit.toml`, or why it could not be read.
pub type Loaded = Result<Arc<Settings>, String>;

/// The settings of every `raykit.toml` a session meets, each read once and
/// kept until [`Workspace::forget`] says it changed.
#[derive(Debug, Default)]
pub struct Workspace {
    overrides: Mutex<Overrides>,
    /// By the `raykit.toml` read.
    loaded: Mutex<HashMap<PathBuf, Loaded>>,
    /// With no `raykit.toml`.
    defaults: Mutex<Option<Arc<Settings>>>,
}

impl Workspace {
    pub fn new(overrides: Overrides) -> Workspace {
        Workspace {
            overrides: Mutex::new(overrides),
            ..Workspace::default()
        }
    }

    /// The settings for the scene at `scene` (a file, or a folder): those
    /// of the nearest `raykit.toml` in its folder or above.
    pub fn for_scene(&self, scene: &Path) -> Loaded {
        let Some(config) = raykit_config::find(scene) else {
            return Ok(self.defaults());
        };
        if let Some(loaded) = lock(&self.loaded).get(&config) {
            return loaded.clone();
        }
        // Read outside the lock: other scenes' settings need not wait.
        let overrides = self.overrides();
        let loaded = raykit_config::load(&config)
            .map(|read| Arc::new(Settings::new(read, &overrides)))
            .map_err(config_error);
        lock(&self.loaded).entry(config).or_insert(loaded).clone()
    }

    /// The settings with no `raykit.toml`, as for an unsaved buffer.
    pub fn defaults(&self) -> Arc<Settings> {
        let overrides = self.overrides();
        lock(&self.defaults)
            .get_or_insert_with(|| Arc::new(Settings::new(LoadedConfig::default(), &overrides)))
            .clone()
    }

    /// Forgets what was read of the `raykit.toml` at `path`, which changed,
    /// appeared or went away; the next scene under it reads it again.
    pub fn forget(&self, path: &Path) {
        lock(&self.loaded).remove(path);
    }

    /// New overrides (the editor's settings changed): every file's
    /// settings are made again.
    pub fn set_overrides(&self, overrides: Overrides) {
        *lock(&self.overrides) = overrides;
        lock(&self.loaded).clear();
        *lock(&self.defaults) = None;
    }

    pub fn overrides(&self) -> Overrides {
        lock(&self.overrides).clone()
    }
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(|poison| poison.into_inner())
}

/// A `raykit.toml` that cannot be had, in words: its path and the reason,
/// or the offending key in its text.
pub fn config_error(error: ConfigError) -> String {
    match error {
        ConfigError::Unreadable { path, error } => {
            format!("cannot read {}: {error}", path.display())
        }
        ConfigError::Invalid { db, diagnostic } => Renderer::new(&db, false).render(&diagnostic),
    }
}

#[cfg(test)]
mod tests;
