//! Where the server may read. A scene from anywhere can name any path in
//! an `#include` or as a texture, and whatever is read shows up in
//! diagnostics, hovers and previews; so the server reads only inside the
//! workspace folders, the folder of the document itself and the include
//! directories of the editor's own settings, unless the user's setting
//! `raykit.allowReadsOutsideWorkspace` says otherwise. Paths are compared
//! after resolving symbolic links, so a link inside the workspace that
//! points out of it is refused too. The include directories of a
//! `raykit.toml` are searched, but, coming with the workspace, they do
//! not widen where the server may read.

use std::io;
use std::path::{Path, PathBuf};

use raykit_preprocessor::FileLoader;
use raykit_render::Resources;
use raykit_scene::{NodeKind, Primitive, Scene, TextureKind};

/// The setting that lifts the confinement.
pub const ALLOW_OUTSIDE_SETTING: &str = "allowReadsOutsideWorkspace";

/// The folders reads are confined to, resolved once per analysis.
#[derive(Clone, Debug)]
pub struct ReadPolicy {
    /// Canonical folders; a file is readable when it lies under one.
    allowed: Vec<PathBuf>,
    /// The user lifted the confinement.
    anywhere: bool,
}

impl ReadPolicy {
    /// `folders` are the workspace folders and the editor's include
    /// directories; `document` is the scene's own path, if it has one.
    pub fn new<'a>(
        folders: impl IntoIterator<Item = &'a Path>,
        document: Option<&'a Path>,
        anywhere: bool,
    ) -> ReadPolicy {
        let own_folder = document.and_then(Path::parent);
        let allowed = folders
            .into_iter()
            .chain(own_folder)
            .filter_map(|folder| std::fs::canonicalize(folder).ok())
            .collect();
        ReadPolicy { allowed, anywhere }
    }

    /// The real path of `path` (links resolved) when it may be read; an
    /// error of kind `PermissionDenied` that says why and how to allow it
    /// when it lies outside; the file system's error (`NotFound`, so that
    /// an include search goes on to the next folder) when it cannot be
    /// resolved at all.
    pub fn check(&self, path: &Path) -> io::Result<PathBuf> {
        let real = std::fs::canonicalize(path)?;
        if self.allows(&real) {
            return Ok(real);
        }
        let resolved = if real == path {
            String::new()
        } else {
            format!(" (it resolves to {})", real.display())
        };
        Err(io::Error::new(
            io::ErrorKind::PermissionDenied,
            format!(
                "it is outside the workspace{resolved}, and the language server reads only inside \
                 the workspace folders, the scene's own folder and the `raykit.includeDirs` \
                 setting; to read it, add its folder to `raykit.includeDirs` or set \
                 `raykit.{ALLOW_OUTSIDE_SETTING}` to true"
            ),
        ))
    }

    fn allows(&self, real: &Path) -> bool {
        self.anywhere || self.allowed.iter().any(|folder| real.starts_with(folder))
    }

    /// Reads the file at `path` if the policy allows it and it is a
    /// regular file: a FIFO would block the analysis and a device such as
    /// `/dev/zero` never ends. A link could be swapped in between the
    /// check and the opening, so on Linux the file actually opened is
    /// asked of the kernel and checked again.
    /// Reads `path` if the policy allows it, at most one byte past `limit`
    /// (enough for the reader to see that it is over the limit).
    fn read(&self, path: &Path, limit: u64) -> io::Result<Vec<u8>> {
        use std::io::Read as _;
        let real = self.check(path)?;
        if !std::fs::metadata(&real)?.is_file() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "it is not a regular file",
            ));
        }
        let file = std::fs::File::open(&real)?;
        #[cfg(target_os = "linux")]
        {
            use std::os::fd::AsRawFd as _;
            let opened = std::fs::read_link(format!("/proc/self/fd/{}", file.as_raw_fd()))?;
            if !self.allows(&opened) {
                return Err(io::Error::new(
                    io::ErrorKind::PermissionDenied,
                    format!("it changed to {} while it was opened", opened.display()),
                ));
            }
        }
        let mut bytes = Vec::new();
        file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
        Ok(bytes)
    }
}

/// The preprocessor's loader, reading only what the policy allows.
pub struct ConfinedLoader<'a>(pub &'a ReadPolicy);

impl FileLoader for ConfinedLoader<'_> {
    fn load(&self, path: &Path) -> io::Result<Vec<u8>> {
        self.0.read(path, u64::MAX)
    }

    fn load_at_most(&self, path: &Path, limit: u64) -> io::Result<Vec<u8>> {
        self.0.read(path, limit)
    }

    fn file_size(&self, path: &Path) -> Option<u64> {
        let real = self.0.check(path).ok()?;
        std::fs::metadata(real).ok().map(|metadata| metadata.len())
    }
}

/// The files drawing `scene` reads (heightfields, image textures,
/// colormaps) that the policy refuses, each as a message naming it; each
/// is looked for where `resources` will look for it.
pub fn refused_data_files(
    scene: &Scene,
    resources: &Resources,
    policy: &ReadPolicy,
) -> Vec<String> {
    let mut refused = Vec::new();
    for (what, name) in data_files(scene) {
        if let Some(found) = resources.locate(name) {
            if let Err(why) = policy.check(&found) {
                refused.push(format!(
                    "the {what} `{name}` ({}) is not read: {why}",
                    found.display()
                ));
            }
        }
    }
    refused
}

/// Every data file the scene names, with what it is.
fn data_files(scene: &Scene) -> Vec<(&'static str, &str)> {
    let mut files = Vec::new();
    for node in &scene.nodes {
        if let NodeKind::Primitive(Primitive::Heightfield { file }) = &node.kind {
            files.push(("heightfield", &**file));
        }
        for texture in node.textures() {
            match &texture.kind {
                TextureKind::Image(image) => files.push(("image", &*image.file)),
                TextureKind::Marble {
                    colormap: Some(map),
                }
                | TextureKind::Fbm {
                    colormap: Some(map),
                    ..
                }
                | TextureKind::Mount { colormap: map, .. } => files.push(("colormap", &**map)),
                _ => {}
            }
        }
    }
    files
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_out_of_the_allowed_folders_are_refused() {
        let inside = tempfile::tempdir().unwrap();
        let outside = tempfile::tempdir().unwrap();
        std::fs::write(outside.path().join("secret.ray"), "sphere 1 0 0 0\n").unwrap();
        std::fs::write(inside.path().join("part.ray"), "sphere 1 0 0 0\n").unwrap();
        std::os::unix::fs::symlink(
            outside.path().join("secret.ray"),
            inside.path().join("link.ray"),
        )
        .unwrap();
        let document = inside.path().join("scene.ray");
        let policy = ReadPolicy::new([], Some(&document), false);
        assert!(policy.check(&inside.path().join("part.ray")).is_ok());
        let part = ConfinedLoader(&policy).load(&inside.path().join("part.ray"));
        assert_eq!(part.unwrap(), b"sphere 1 0 0 0\n");
        let through_link = ConfinedLoader(&policy).load(&inside.path().join("link.ray"));
        assert_eq!(
            through_link.unwrap_err().kind(),
            io::ErrorKind::PermissionDenied
        );
        let refused = policy.check(&inside.path().join("link.ray")).unwrap_err();
        assert_eq!(refused.kind(), io::ErrorKind::PermissionDenied);
        assert!(refused.to_string().contains("resolves to"), "{refused}");
        let escaped = policy.check(
            &inside.path().join("../").join(
                outside
                    .path()
                    .file_name()
                    .map(Path::new)
                    .unwrap()
                    .join("secret.ray"),
            ),
        );
        assert_eq!(escaped.unwrap_err().kind(), io::ErrorKind::PermissionDenied);
        let missing = policy.check(&inside.path().join("none.ray")).unwrap_err();
        assert_eq!(missing.kind(), io::ErrorKind::NotFound);

        let widened = ReadPolicy::new([outside.path()], Some(&document), false);
        assert!(widened.check(&inside.path().join("link.ray")).is_ok());
        let anywhere = ReadPolicy::new([], None, true);
        assert!(anywhere.check(&outside.path().join("secret.ray")).is_ok());
        // Allowed, but endless: refused without reading.
        let device = ConfinedLoader(&anywhere).load(Path::new("/dev/zero"));
        assert_eq!(device.unwrap_err().kind(), io::ErrorKind::InvalidInput);
    }

    #[test]
    fn reading_stops_one_byte_past_the_limit() {
        let inside = tempfile::tempdir().unwrap();
        let part = inside.path().join("part.ray");
        std::fs::write(&part, "sphere 1 0 0 0\n".repeat(100)).unwrap();
        let policy = ReadPolicy::new([], Some(&inside.path().join("scene.ray")), false);
        let read = ConfinedLoader(&policy).load_at_most(&part, 10).unwrap();
        assert_eq!(read.len(), 11);
    }
}
