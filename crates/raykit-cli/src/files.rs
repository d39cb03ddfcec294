//! Reading scenes and writing results safely: a scene larger than the file
//! size limit is refused before it is read, and every file raykit writes
//! (`fmt`, `check --fix`, `render`) is replaced atomically, so that a
//! reader, a crash or an interruption sees the old file or the whole new
//! one, never a part.
//!
//! A write goes to a temporary file beside the target, named
//! `.NAME.XXXXXX.raykit-tmp`, which is renamed over the target once it is
//! complete and on disk. SIGINT, SIGTERM and SIGHUP are held off while a
//! write is under way: the write finishes (or its temporary file is
//! removed) and the process then exits, so no temporary file is left
//! behind. SIGKILL cannot be held off: it may leave a temporary file, but
//! never a damaged target.

use std::ffi::c_int;
use std::io::{self, Read, Write};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, AtomicUsize, Ordering};

use raykit_span::FileBytes;

/// The text of the message that names the file size limit and its key.
pub fn file_size_limit(limit: u64) -> String {
    format!("the file size limit ({limit} bytes, `limits.file-size` in raykit.toml)")
}

/// From this size on a scene file is mapped rather than read: the size
/// from which raykit-parser cuts a root file into segments that a check
/// reads on two threads (`raykit_parser::Reading::DEFAULT`).
#[cfg(all(unix, feature = "mapped-files"))]
const MAP_FROM_BYTES: u64 = 1 << 20;

/// Reads the scene at `path`, refusing one larger than `limit` bytes
/// without reading it (a file that grows while it is read is cut off one
/// byte past the limit, so the refusal still holds). A large scene's file
/// is mapped instead of read, when it can be
/// ([`raykit_span::FileBytes::Mapped`] says why and at what risk).
pub fn read_scene(path: &Path, limit: u64) -> Result<FileBytes, String> {
    let name = path.display().to_string();
    let cannot_read = |err: io::Error| format!("cannot read {name}: {err}");
    let file = std::fs::File::open(path).map_err(cannot_read)?;
    let metadata = file.metadata().map_err(cannot_read)?;
    let size = metadata.len();
    if size > limit {
        return Err(too_large(&name, Some(size), limit));
    }
    #[cfg(all(unix, feature = "mapped-files"))]
    if metadata.is_file() && size >= MAP_FROM_BYTES {
        report_files_cut_short();
        if let Ok(mapped) = FileBytes::map(&file) {
            let mapped_size = mapped.as_slice().len() as u64;
            if mapped_size > limit {
                return Err(too_large(&name, Some(mapped_size), limit));
            }
            return Ok(mapped);
        }
    }
    read_at_most(file, &name, size, limit).map(FileBytes::from)
}

/// A mapped file that another program cuts short while it is read loses
/// its pages, and the next read of one raises SIGBUS. This turns that
/// crash into a message and exit status 2 (a file that cannot be read).
/// Nothing is left half written: a mapped file is only ever read while
/// its scene is analysed, before any write begins.
#[cfg(all(unix, feature = "mapped-files"))]
fn report_files_cut_short() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let handler: extern "C" fn(c_int) = on_bus_error;
        // SAFETY: `on_bus_error` calls only `write` and `_exit`, both
        // async-signal-safe.
        unsafe {
            libc::signal(libc::SIGBUS, handler as libc::sighandler_t);
        }
    });
}

#[cfg(all(unix, feature = "mapped-files"))]
extern "C" fn on_bus_error(_signum: c_int) {
    const MESSAGE: &[u8] =
        b"error: a scene file was cut short by another program while raykit read it; nothing was written\n";
    // SAFETY: both are async-signal-safe; the process ends here.
    unsafe {
        libc::write(libc::STDERR_FILENO, MESSAGE.as_ptr().cast(), MESSAGE.len());
        libc::_exit(2)
    }
}

/// What standard input is called in reports and where it is taken to be
/// (for its includes, data files and raykit.toml): the `--stdin-filename`
/// given, else `<stdin>` in the current folder.
pub fn stdin_location(stdin_filename: Option<&Path>) -> (String, Option<PathBuf>) {
    let cwd = std::env::current_dir().ok();
    match stdin_filename {
        Some(name) => (
            name.display().to_string(),
            Some(cwd.map_or_else(|| name.to_path_buf(), |cwd| cwd.join(name))),
        ),
        None => ("<stdin>".to_owned(), cwd.map(|dir| dir.join("<stdin>"))),
    }
}

/// Reads standard input, giving up one byte past `limit` (a pipe has no
/// size to look at first).
pub fn read_stdin(limit: u64) -> Result<FileBytes, String> {
    let bytes = read_at_most(io::stdin().lock(), "standard input", 0, limit)?;
    Ok(bytes.into())
}

fn read_at_most(
    source: impl Read,
    name: &str,
    expected: u64,
    limit: u64,
) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::with_capacity(expected as usize);
    source
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|err| format!("cannot read {name}: {err}"))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(name, None, limit));
    }
    Ok(bytes)
}

/// `size` is `None` when the reading stopped at the limit.
fn too_large(name: &str, size: Option<u64>, limit: u64) -> String {
    let limit = file_size_limit(limit);
    match size {
        Some(size) => format!("{name} is {size} bytes, more than {limit}; it is not read"),
        None => format!("{name} is larger than {limit}; it is not read"),
    }
}

/// Replaces the file at `path` (through a symlink: its target) with
/// `bytes`, or creates it. An existing file keeps its permissions and,
/// where allowed, its owner. A file without any write permission is
/// refused even for root, who could otherwise replace it: its mode says
/// it is not to be changed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let existing = match std::fs::canonicalize(path) {
        Ok(target) => Some(target),
        Err(err) if err.kind() == io::ErrorKind::NotFound => None,
        Err(err) => return Err(err),
    };
    let target = existing.clone().unwrap_or_else(|| path.to_path_buf());
    let original = match &existing {
        Some(target) => Some(writable_metadata(target)?),
        None => None,
    };
    let dir = match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
    // Declared first, so that it is dropped last: after the temporary
    // file is renamed or removed.
    let _writing = WriteGuard::begin()?;
    let mut temp = tempfile::Builder::new()
        .prefix(&format!(".{}.", name.to_string_lossy()))
        .suffix(".raykit-tmp")
        // The mode a new file would get: the process's umask applies.
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(&dir)?;
    temp.write_all(bytes)?;
    if let Some(original) = &original {
        let file = temp.as_file();
        if file.metadata()?.uid() != original.uid() || file.metadata()?.gid() != original.gid() {
            // Only root may give a file away; anyone else keeps the new
            // file as their own, as any editor would.
            let _ = std::os::unix::fs::fchown(file, Some(original.uid()), Some(original.gid()));
        }
        file.set_permissions(original.permissions())?;
    }
    temp.as_file().sync_all()?;
    temp.persist(&target).map_err(|err| err.error)?;
    Ok(())
}

/// The metadata of an existing target, or why it may not be replaced.
fn writable_metadata(target: &Path) -> io::Result<std::fs::Metadata> {
    let metadata = std::fs::metadata(target)?;
    if metadata.permissions().readonly() {
        return Err(io::Error::new(
            io::ErrorKind::PermissionDenied,
            "the file is read-only",
        ));
    }
    // The kernel's own check: refuses an immutable file (`chattr +i`) even
    // to root, and a file its owner has closed to us.
    std::fs::OpenOptions::new().write(true).open(target)?;
    Ok(metadata)
}

/// The signal that asked the process to stop, or 0.
static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);
/// Writes begun and not yet finished.
static WRITES_UNDER_WAY: AtomicUsize = AtomicUsize::new(0);

/// Makes SIGINT, SIGTERM and SIGHUP wait for any write under way; see the
/// module documentation. Called by the commands that write files.
pub fn hold_interrupts_during_writes() {
    let handler: extern "C" fn(c_int) = on_stop_signal;
    for signum in [libc::SIGHUP, libc::SIGINT, libc::SIGTERM] {
        // SAFETY: `on_stop_signal` only touches atomics and calls `_exit`
        // (which ends the process at once), both async-signal-safe.
        unsafe {
            libc::signal(signum, handler as libc::sighandler_t);
        }
    }
}

extern "C" fn on_stop_signal(signum: c_int) {
    STOP_SIGNAL.store(signum, Ordering::SeqCst);
    if WRITES_UNDER_WAY.load(Ordering::SeqCst) == 0 {
        // SAFETY: `_exit` is async-signal-safe; no write is under way, so
        // no temporary file exists.
        unsafe { libc::_exit(128 + signum) }
    }
}

/// One write under way. The last to finish after a stop signal ends the
/// process; a write that would begin after one does not.
struct WriteGuard;

impl WriteGuard {
    fn begin() -> io::Result<WriteGuard> {
        WRITES_UNDER_WAY.fetch_add(1, Ordering::SeqCst);
        // Counted before the signal is looked at: a handler that saw no
        // write under way has already stored its signal, which is seen here.
        let guard = WriteGuard;
        if STOP_SIGNAL.load(Ordering::SeqCst) != 0 {
            return Err(io::Error::new(io::ErrorKind::Interrupted, "interrupted"));
        }
        Ok(guard)
    }
}

impl Drop for WriteGuard {
    fn drop(&mut self) {
        let before = WRITES_UNDER_WAY.fetch_sub(1, Ordering::SeqCst);
        let signum = STOP_SIGNAL.load(Ordering::SeqCst);
        if signum != 0 && before == 1 {
            // SAFETY: `_exit` ends the process; the last write is done and
            // its temporary file renamed or removed.
            unsafe { libc::_exit(128 + signum) }
        }
    }
}
