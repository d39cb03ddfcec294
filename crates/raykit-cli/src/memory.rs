//! The allocator, and when it gives freed memory back.

// A scene is many small syntax-tree and scene nodes; mimalloc allocates
// and frees them markedly faster than the system allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (the same in its v2 and v3 headers;
/// the Rust bindings do not name it).
const MIMALLOC_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// From this size on a scene file is mapped rather than read, and the
/// check runs with freed memory given back at once: the size from which
/// raykit-parser cuts a root file into segments that a check reads on two
/// threads (`raykit_parser::Reading::DEFAULT`).
const LARGE_SCENE_BYTES: usize = 1 << 20;

/// A scene of this many bytes is large: it is mapped rather than read
/// (`crate::files::read_scene`), and memory is set up for it.
pub fn is_large_scene(scene_bytes: usize) -> bool {
    scene_bytes >= LARGE_SCENE_BYTES
}

/// Sets the allocator and the kernel up for a scene of `scene_bytes`,
/// before its bytes are read.
///
/// By default mimalloc keeps freed pages for a while before it gives them
/// back, so memory freed while a large scene is read (each piece once it
/// is built into the scene, each batch's parsers) still counts at the
/// peak: the 3.2 MB sphere benchmark scene peaks at 25,400 KiB that way
/// instead of 23,400 (2026-12-21; 41,700 against 28,400 while the check
/// still grew vectors by doubling). For small
/// scenes giving pages back costs time and saves nothing that matters (a
/// folder of 1,000 of them made 2,566 `madvise` calls), so only a scene of
/// [`LARGE_SCENE_BYTES`] or more turns it on, for the rest of the run.
pub fn prepare_for_scene(scene_bytes: usize) {
    if is_large_scene(scene_bytes) {
        // SAFETY: sets a plain integer option; mimalloc reads it when it
        // next decides whether to purge.
        unsafe { libmimalloc_sys::mi_option_set(MIMALLOC_PURGE_DELAY, 0) };
    }
}

/// Runs every command on 4 KiB pages. mimalloc asks for transparent huge
/// pages for its memory unless built without (its `no_thp` feature, which
/// this crate turns on): where the kernel grants them on request only
/// (`madvise`, as here), even a one-line check then zeroed a 2 MiB page
/// at start-up. Side by side (2026-12-22, bench of `raykit check`), 4 KiB
/// pages made a folder of 1,000 scenes peak at 7 MB instead of 24 and one
/// of 10,000 at 11 MB instead of 33, the sphere scene 18 MB instead of 21,
/// and none slower; on two threads each thread's memory fills 2 MiB
/// regions of its own. The `prctl` does the same where the kernel gives
/// huge pages unasked (`always`), for what is allocated from here on.
pub fn set_up() {
    // SAFETY: integer arguments only; it changes how the kernel backs
    // this process's later page faults, nothing Rust relies on.
    unsafe { libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0) };
}
