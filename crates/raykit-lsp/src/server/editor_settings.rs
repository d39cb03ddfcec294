//! What the editor's own settings say: which inlay hints to show, and the
//! include directories, defines and read policy it adds to `raykit.toml`.

use super::*;

/// Which kinds of inlay hints the user wants (`inlayHints.parameters` and
/// `inlayHints.values` in the initialization options or the `raykit`
/// settings section).
#[derive(Clone, Copy)]
pub(super) struct InlayChoice {
    pub(super) parameters: bool,
    pub(super) values: bool,
}

impl InlayChoice {
    pub(super) fn update(&mut self, settings: &serde_json::Value) {
        let hints = &settings["inlayHints"];
        if let Some(on) = hints["parameters"].as_bool() {
            self.parameters = on;
        }
        if let Some(on) = hints["values"].as_bool() {
            self.values = on;
        }
    }

    pub(super) fn wants(self, kind: InlayKind) -> bool {
        match kind {
            InlayKind::Parameter => self.parameters,
            InlayKind::Value => self.values,
        }
    }
}

/// What the editor's own settings add to `raykit.toml`: include
/// directories and defines (after the file's, as `-I` and `-D` on the
/// command line), and whether reads may leave the workspace.
#[derive(Clone, Default)]
pub(super) struct EditorPreprocess {
    include_dirs: Vec<PathBuf>,
    defines: Vec<String>,
    reads_anywhere: bool,
}

impl EditorPreprocess {
    /// What the editor lays over `raykit.toml`, as `-I` and `-D` would.
    pub(super) fn overrides(&self) -> raykit_settings::Overrides {
        raykit_settings::Overrides {
            include_dirs: self.include_dirs.clone(),
            defines: self.defines.clone(),
            ..raykit_settings::Overrides::default()
        }
    }

    pub(super) fn update(&mut self, settings: &serde_json::Value) {
        let strings = |key: &str| {
            settings[key].as_array().map(|values| {
                values
                    .iter()
                    .filter_map(|v| v.as_str().map(str::to_owned))
                    .collect::<Vec<_>>()
            })
        };
        if let Some(dirs) = strings("includeDirs") {
            self.include_dirs = dirs.into_iter().map(Into::into).collect();
        }
        if let Some(defines) = strings("defines") {
            self.defines = defines;
        }
        if let Some(anywhere) = settings[confine::ALLOW_OUTSIDE_SETTING].as_bool() {
            self.reads_anywhere = anywhere;
        }
    }

    /// Where an analysis of the document at `path` may read.
    pub(super) fn read_policy(&self, workspace: &[PathBuf], path: Option<&Path>) -> ReadPolicy {
        let folders = workspace.iter().chain(&self.include_dirs);
        ReadPolicy::new(folders.map(PathBuf::as_path), path, self.reads_anywhere)
    }
}
