//! The allocator, and the size of the pages the kernel gives it.

// A scene is many small syntax-tree and scene nodes; mimalloc allocates
// and frees them markedly faster than the system allocator. It keeps
// freed pages for a second before it gives them back, and raykit leaves
// it so: giving them back at once (as raykit did until 2026-12-22) made
// the sphere benchmark scene's peak 1.5 MB smaller (18.8 MB against
// 20.3) and its check 5% slower, each page given back being faulted in
// again, and zeroed, for the next batch's pieces (3,640 page faults
// against 2,900; on this VM a fault costs about 3 µs).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
