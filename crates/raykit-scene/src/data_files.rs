//! Where a scene's data files (images, heightfields, colormaps) are
//! looked for: one rule that the linter, the renderer and the language
//! server's read policy all follow, so that `raykit check`, `raykit
//! render` and the editor always find the same files.

use std::path::{Path, PathBuf};

/// The folders searched, in order, for a data file named by a relative
/// path; an absolute name is taken as it is.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DataSearch {
    dirs: Vec<PathBuf>,
}

impl DataSearch {
    /// Beside the scene file, then in each include directory (as for
    /// `#include "..."`).
    pub fn new(scene: Option<&Path>, include_dirs: &[PathBuf]) -> DataSearch {
        let beside = scene
            .and_then(Path::parent)
            .map(|dir| {
                if dir.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    dir
                }
            })
            .map(Path::to_path_buf);
        DataSearch {
            dirs: beside
                .into_iter()
                .chain(include_dirs.iter().cloned())
                .collect(),
        }
    }

    pub fn dirs(&self) -> &[PathBuf] {
        &self.dirs
    }

    /// Every place `name` may be, in the order they are tried.
    pub fn candidates(&self, name: &str) -> Vec<PathBuf> {
        let path = Path::new(name);
        if path.is_absolute() {
            return vec![path.to_path_buf()];
        }
        self.dirs.iter().map(|dir| dir.join(path)).collect()
    }

    /// The first of the candidates that is a file.
    pub fn locate(&self, name: &str) -> Option<PathBuf> {
        self.candidates(name)
            .into_iter()
            .find(|path| path.is_file())
    }
}

/// The folders as given, in order.
impl From<Vec<PathBuf>> for DataSearch {
    fn from(dirs: Vec<PathBuf>) -> DataSearch {
        DataSearch { dirs }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scenes_folder_comes_first_then_the_include_dirs() {
        let search = DataSearch::new(
            Some(Path::new("/scenes/a.ray")),
            &[PathBuf::from("/lib"), PathBuf::from("more")],
        );
        assert_eq!(
            search.candidates("t.hf"),
            [
                PathBuf::from("/scenes/t.hf"),
                PathBuf::from("/lib/t.hf"),
                PathBuf::from("more/t.hf")
            ]
        );
        assert_eq!(search.candidates("/abs/t.hf"), [PathBuf::from("/abs/t.hf")]);
        // A scene named without a folder is in the current one.
        let here = DataSearch::new(Some(Path::new("a.ray")), &[]);
        assert_eq!(here.candidates("t.hf"), [PathBuf::from("./t.hf")]);
        assert!(DataSearch::new(None, &[]).candidates("t.hf").is_empty());
    }

    #[test]
    fn locate_finds_the_first_file() {
        let dir = std::env::temp_dir().join(format!("raykit-data-{}", std::process::id()));
        let (first, second) = (dir.join("first"), dir.join("second"));
        std::fs::create_dir_all(&first).unwrap();
        std::fs::create_dir_all(&second).unwrap();
        std::fs::write(second.join("t.hf"), b"x").unwrap();
        let search = DataSearch::from(vec![first.clone(), second.clone()]);
        assert_eq!(search.locate("t.hf"), Some(second.join("t.hf")));
        std::fs::write(first.join("t.hf"), b"x").unwrap();
        assert_eq!(search.locate("t.hf"), Some(first.join("t.hf")));
        assert_eq!(search.locate("missing.hf"), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
