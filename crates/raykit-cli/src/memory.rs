//! The allocator, and the size of the pages the kernel gives it.
//!
//! mimalloc everywhere. On Linux, with the `huge-pages` feature (on by
//! default), large blocks go on huge pages ([`huge_pages`]); elsewhere, or
//! without it, mimalloc is used as it is and there is nothing to set up.

#[cfg(all(target_os = "linux", feature = "huge-pages"))]
mod huge_pages;

#[cfg(all(target_os = "linux", feature = "huge-pages"))]
pub use huge_pages::set_up;

#[cfg(not(all(target_os = "linux", feature = "huge-pages")))]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Plain mimalloc: nothing to set up.
#[cfg(not(all(target_os = "linux", feature = "huge-pages")))]
pub fn set_up() {}
