//! mimalloc with large blocks on huge pages, on Linux (the `huge-pages`
//! feature): the kernel is asked to back blocks of 4 MiB or more with
//! 2 MiB pages while they are held, and every other page stays 4 KiB.

use std::alloc::{GlobalAlloc, Layout};

use mimalloc::MiMalloc;

// A scene is many small syntax-tree and scene nodes; mimalloc allocates
// and frees them markedly faster than the system allocator. It keeps
// freed pages for a second before it gives them back, and raykit leaves
// it so: giving them back at once (as raykit did until 2026-12-22) made
// the sphere benchmark scene's peak 1.5 MB smaller (18.8 MB against
// 20.3) and its check 5% slower, each page given back being faulted in
// again, and zeroed, for the next batch's pieces (3,640 page faults
// against 2,900; on this VM a fault costs about 3 µs).
#[global_allocator]
static ALLOCATOR: HugeBlocks = HugeBlocks;

/// A block this large is advised onto huge pages: it always holds at
/// least one whole 2 MiB page.
const HUGE_BLOCK_BYTES: usize = 4 << 20;

/// The size of a transparent huge page on x86-64 and most arm64 kernels.
const HUGE_PAGE_BYTES: usize = 2 << 20;

/// Linux 6.18's `PR_THP_DISABLE_EXCEPT_ADVISED` (not yet in the libc
/// crate): huge pages only where `madvise` asks for them.
const PR_THP_DISABLE_EXCEPT_ADVISED: libc::c_ulong = 1 << 1;

/// mimalloc on 4 KiB pages, except for blocks of [`HUGE_BLOCK_BYTES`] or
/// more, which the kernel is asked to back with 2 MiB pages while they
/// are held. A large scene's nodes are one such block, filled from the
/// front, and faulting it in 4 KiB at a time was the largest cost after
/// the parser's own (1,730 of the sphere scene's 2,860 page faults); on
/// huge pages its check took 11% less time side by side (43.7 ms against
/// 49.1, median of 30) for 1.7 MB more peak memory (20.8 MB against 19.1).
/// A block that grows is moved by hand, so that what it held is copied
/// onto huge pages too. The advice is withdrawn before a block is freed:
/// the small blocks mimalloc later carves out of the same memory are
/// faulted in on 4 KiB pages once the huge ones are given back (mimalloc
/// gives freed memory back after a second; until then they sit on them).
struct HugeBlocks;

// SAFETY: every call is passed on to mimalloc unchanged; the advice only
// changes how the kernel backs the pages of a block while it is held.
unsafe impl GlobalAlloc for HugeBlocks {
    #[inline(always)]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract, passed on.
        let block = unsafe { MiMalloc.alloc(layout) };
        advise(block, layout.size(), libc::MADV_HUGEPAGE);
        block
    }

    #[inline(always)]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract, passed on.
        let block = unsafe { MiMalloc.alloc_zeroed(layout) };
        advise(block, layout.size(), libc::MADV_HUGEPAGE);
        block
    }

    // Out of line, as is `realloc`: inlined, their size test made the many
    // small functions that free or shrink a vector too large to inline in
    // turn (2% more instructions for the sphere check).
    #[inline(never)]
    unsafe fn dealloc(&self, block: *mut u8, layout: Layout) {
        advise(block, layout.size(), libc::MADV_NOHUGEPAGE);
        // SAFETY: the caller's contract, passed on.
        unsafe { MiMalloc.dealloc(block, layout) }
    }

    #[inline(never)]
    unsafe fn realloc(&self, block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if layout.size().max(new_size) < HUGE_BLOCK_BYTES {
            // SAFETY: the caller's contract, passed on.
            return unsafe { MiMalloc.realloc(block, layout, new_size) };
        }
        // SAFETY: the caller's contract, passed on.
        unsafe { realloc_large(block, layout, new_size) }
    }
}

/// [`GlobalAlloc::realloc`] where the block is large before or after: the
/// advice follows it. A block that grows is moved here, into a new block
/// advised before the copy fills it (mimalloc would copy first).
///
/// # Safety
///
/// That of [`GlobalAlloc::realloc`].
#[cold]
#[inline(never)]
unsafe fn realloc_large(block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
    if new_size > layout.size() {
        // SAFETY: `new_size` is non-zero and, by the caller's contract,
        // fits the alignment of `layout` without overflow.
        let new_layout = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        // SAFETY: a non-zero size, as above.
        let moved = unsafe { HugeBlocks.alloc(new_layout) };
        if !moved.is_null() {
            // SAFETY: both blocks are held and distinct; the old one holds
            // `layout.size()` bytes, the new one more.
            unsafe {
                std::ptr::copy_nonoverlapping(block, moved, layout.size());
                HugeBlocks.dealloc(block, layout);
            }
        }
        return moved;
    }
    advise(block, layout.size(), libc::MADV_NOHUGEPAGE);
    // SAFETY: the caller's contract, passed on.
    let moved = unsafe { MiMalloc.realloc(block, layout, new_size) };
    if moved.is_null() {
        // The block is still held, as it was.
        advise(block, layout.size(), libc::MADV_HUGEPAGE);
    } else {
        advise(moved, new_size, libc::MADV_HUGEPAGE);
    }
    moved
}

/// Gives the kernel `advice` for the whole huge pages inside a block of
/// [`HUGE_BLOCK_BYTES`] or more; nothing for a smaller one.
#[inline(always)]
fn advise(block: *mut u8, size: usize, advice: libc::c_int) {
    if size >= HUGE_BLOCK_BYTES && !block.is_null() {
        advise_huge_pages(block, size, advice);
    }
}

#[cold]
#[inline(never)]
fn advise_huge_pages(block: *mut u8, size: usize, advice: libc::c_int) {
    let start = (block as usize).next_multiple_of(HUGE_PAGE_BYTES);
    let end = (block as usize + size) / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
    if end > start {
        // SAFETY: the range lies inside a block this process holds; the
        // advice changes how its pages are backed, never their contents.
        // A kernel without huge pages refuses it, which changes nothing.
        unsafe { libc::madvise(start as *mut libc::c_void, end - start, advice) };
    }
}

/// Runs every command on 4 KiB pages except where [`HugeBlocks`] asks for
/// huge ones. mimalloc asks for transparent huge pages for all its memory
/// unless built without (its `no_thp` feature, which this crate turns on):
/// where the kernel grants them on request only (`madvise`, as here), even
/// a one-line check then zeroed a 2 MiB page at start-up. Side by side
/// (2026-12-22, bench of `raykit check`), 4 KiB pages made a folder of
/// 1,000 scenes peak at 7 MB instead of 24 and one of 10,000 at 11 MB
/// instead of 33, the sphere scene 18 MB instead of 21, and none slower;
/// on two threads each thread's memory fills 2 MiB regions of its own.
/// The `prctl` does the same where the kernel gives huge pages unasked
/// (`always`); a kernel older than 6.18 does not know the exception for
/// advised memory, and there every block stays on 4 KiB pages.
pub fn set_up() {
    // SAFETY: integer arguments only; it changes how the kernel backs
    // this process's later page faults, nothing Rust relies on.
    // prctl reads its arguments as `unsigned long`s.
    let (off, on): (libc::c_ulong, libc::c_ulong) = (0, 1);
    unsafe {
        let except_advised = libc::prctl(
            libc::PR_SET_THP_DISABLE,
            on,
            PR_THP_DISABLE_EXCEPT_ADVISED,
            off,
            off,
        );
        if except_advised != 0 {
            libc::prctl(libc::PR_SET_THP_DISABLE, on, off, off, off);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What /proc/self/smaps says of the mapping that holds `address`:
    /// its `VmFlags` (`hg`: advised onto huge pages) and whether huge
    /// pages may back it (`THPeligible`); `None` where nothing is mapped
    /// (mimalloc may unmap a freed block).
    fn mapping(address: usize) -> Option<Mapping> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").expect("smaps is readable");
        let mut found: Option<Mapping> = None;
        for line in smaps.lines() {
            let range = line.split_whitespace().next().unwrap_or("");
            if let Some((low, high)) = range.split_once('-') {
                if let (Ok(low), Ok(high)) = (
                    usize::from_str_radix(low, 16),
                    usize::from_str_radix(high, 16),
                ) {
                    if found.is_some() {
                        break;
                    }
                    if (low..high).contains(&address) {
                        found = Some(Mapping::default());
                    }
                    continue;
                }
            }
            let Some(mapping) = found.as_mut() else {
                continue;
            };
            if let Some(flags) = line.strip_prefix("VmFlags:") {
                mapping.advised = flags.split_whitespace().any(|flag| flag == "hg");
            } else if let Some(eligible) = line.strip_prefix("THPeligible:") {
                mapping.eligible = eligible.trim() == "1";
            }
        }
        found
    }

    #[derive(Default, Debug, PartialEq)]
    struct Mapping {
        advised: bool,
        eligible: bool,
    }

    fn advised(address: usize) -> bool {
        mapping(address).is_some_and(|mapping| mapping.advised)
    }

    /// Whether the kernel took the exception for advised memory;
    /// `PR_GET_THP_DISABLE` gives the flags set, plus one.
    fn huge_pages_where_advised() -> bool {
        // SAFETY: no arguments; it only reads the process's setting.
        let setting = unsafe { libc::prctl(libc::PR_GET_THP_DISABLE, 0, 0, 0, 0) };
        setting == 1 | PR_THP_DISABLE_EXCEPT_ADVISED as libc::c_int
    }

    /// Whether the kernel gives huge pages at all, to advised memory at
    /// least.
    fn kernel_has_huge_pages() -> bool {
        let setting = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled")
            .unwrap_or_default();
        setting.contains("[always]") || setting.contains("[madvise]")
    }

    /// Whether the kernel knows that exception: Linux 6.18 or later.
    fn kernel_knows_the_exception() -> bool {
        let release = std::fs::read_to_string("/proc/sys/kernel/osrelease").unwrap_or_default();
        let mut numbers = release
            .split(|c: char| !c.is_ascii_digit())
            .map(|part| part.parse::<u32>().unwrap_or(0));
        let version = (numbers.next().unwrap_or(0), numbers.next().unwrap_or(0));
        version >= (6, 18)
    }

    #[test]
    fn a_large_block_is_advised_onto_huge_pages_while_it_is_held() {
        set_up();
        let large = vec![1u8; 8 << 20];
        let start = large.as_ptr() as usize;
        let first_huge_page = start.next_multiple_of(HUGE_PAGE_BYTES);
        let held = mapping(first_huge_page).expect("a held block is mapped");
        assert!(held.advised);
        if kernel_knows_the_exception() {
            assert!(huge_pages_where_advised());
            if kernel_has_huge_pages() {
                assert!(held.eligible, "huge pages may back the block");
            }
        }
        if first_huge_page != start {
            // The advice stops at the block's whole huge pages.
            assert!(!advised(start));
        }

        let grown = {
            let mut grown = large;
            grown.resize(24 << 20, 2);
            grown
        };
        assert!(grown[..8 << 20].iter().all(|&byte| byte == 1));
        assert!(grown[8 << 20..].iter().all(|&byte| byte == 2));
        let grown_page = (grown.as_ptr() as usize).next_multiple_of(HUGE_PAGE_BYTES);
        assert!(advised(grown_page));
        assert!(advised(grown_page + (16 << 20)));
        if grown_page != first_huge_page {
            assert!(!advised(first_huge_page));
        }

        drop(grown);
        assert!(!advised(grown_page));
    }

    #[test]
    fn a_small_block_stays_on_small_pages() {
        set_up();
        let small = vec![1u8; HUGE_BLOCK_BYTES - 1];
        let middle = small.as_ptr() as usize + small.len() / 2;
        let held = mapping(middle).expect("a held block is mapped");
        assert!(!held.advised);
    }
}
