//! The process's large arrays on transparent huge pages: [`LargePages`], a global allocator
//! for the `obsblock` binary and the Python module that asks Linux (`madvise(MADV_HUGEPAGE)`)
//! to back every allocation of at least [`LARGE_PAGE_BYTES`] by 2 MiB pages.
//!
//! Why: a product with the Laplacian of a small-world network gathers its input vector at the
//! rewired edges' random columns. Once the vector outgrows the last-level cache (32 MiB here:
//! 4 * 10^6 nodes), every such gather misses the cache *and* the TLB, whose 4 KiB pages cover
//! only a few megabytes. With 2 MiB pages the page walks go: a 10^7-node Watts–Strogatz
//! state-feedback design took 190 s instead of 236 s (BENCHMARKS.md). Systems whose
//! transparent huge pages are set to `madvise` (Debian's default) only give them to memory
//! that asks; `always` needs no advice, and `never` ignores it.
//!
//! Allocations this large are fresh `mmap` regions in every common `malloc`, untouched until
//! written, so the advice holds from the first page fault. Smaller ones, and other systems,
//! are served by [`std::alloc::System`] unchanged.

use std::alloc::{GlobalAlloc, Layout, System};

/// Allocations from this size on are advised: 64 MiB, twice the last-level cache of the
/// machines measured, so the vectors of networks whose products still run from the cache
/// (10^6 nodes: 8 MB) keep ordinary pages.
pub const LARGE_PAGE_BYTES: usize = 64 << 20;

/// [`System`], with huge pages advised for large allocations (see the module documentation).
/// Install it in a binary with
/// `#[global_allocator] static ALLOCATOR: obsblock_graph::LargePages = obsblock_graph::LargePages;`.
#[derive(Debug, Clone, Copy, Default)]
pub struct LargePages;

// SAFETY: every method forwards to `System` with the same arguments; `advise` only gives the
// kernel advice about pages inside the block `System` returned.
unsafe impl GlobalAlloc for LargePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is `System.alloc`'s.
        let block = unsafe { System.alloc(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let block = unsafe { System.alloc_zeroed(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn dealloc(&self, block: *mut u8, layout: Layout) {
        // SAFETY: `block` came from `System` (every allocation here does), with this layout.
        unsafe { System.dealloc(block, layout) }
    }

    unsafe fn realloc(&self, block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for `dealloc`; the caller's contract for `realloc` is `System.realloc`'s.
        let moved = unsafe { System.realloc(block, layout, new_size) };
        advise(moved, new_size);
        moved
    }
}

/// The 2 MiB-aligned interior of a block of `size` bytes at `block`, advised for huge pages
/// when the block is large (nothing elsewhere, or when it failed).
fn advise(block: *mut u8, size: usize) {
    if block.is_null() || size < LARGE_PAGE_BYTES {
        return;
    }
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let start = (block as usize).next_multiple_of(HUGE);
        let end = (block as usize + size) / HUGE * HUGE;
        if end > start {
            // SAFETY: `[start, end)` lies inside the block just allocated, which is mapped;
            // MADV_HUGEPAGE changes no contents, and a refusal (no THP in the kernel) is
            // harmless, so its result is not needed.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `VmFlags` line of the mapping of `/proc/self/smaps` that contains `address`.
    #[cfg(target_os = "linux")]
    fn flags_at(address: usize) -> Option<String> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
        let mut inside = false;
        for line in smaps.lines() {
            let range = line.split_whitespace().next().unwrap_or("");
            if let Some((a, b)) = range.split_once('-')
                && let (Ok(a), Ok(b)) = (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16))
            {
                inside = (a..b).contains(&address);
                continue;
            }
            if inside && line.starts_with("VmFlags:") {
                return Some(line.to_string());
            }
        }
        None
    }

    #[test]
    fn a_large_block_is_advised_for_huge_pages_and_holds_its_contents() {
        let layout = Layout::array::<f64>(LARGE_PAGE_BYTES / 8 + 1000).expect("a valid layout");
        // SAFETY: a nonzero layout; the block is written and read within its size, then freed
        // with the same layout.
        unsafe {
            let block = LargePages.alloc_zeroed(layout).cast::<f64>();
            assert!(!block.is_null());
            let len = layout.size() / 8;
            assert!((0..len).step_by(4096).all(|i| *block.add(i) == 0.0));
            for i in (0..len).step_by(512) {
                *block.add(i) = i as f64;
            }
            assert!((0..len).step_by(512).all(|i| *block.add(i) == i as f64));
            #[cfg(target_os = "linux")]
            if std::path::Path::new("/sys/kernel/mm/transparent_hugepage/enabled").exists() {
                let middle = block.add(len / 2) as usize;
                let flags = flags_at(middle).expect("the block's mapping in /proc/self/smaps");
                assert!(flags.split_whitespace().any(|f| f == "hg"), "{flags}");
            }
            let grown = LargePages
                .realloc(block.cast(), layout, layout.size() * 2)
                .cast::<f64>();
            assert!(!grown.is_null());
            assert_eq!(*grown.add(512), 512.0);
            LargePages.dealloc(
                grown.cast(),
                Layout::from_size_align(layout.size() * 2, layout.align()).expect("a valid layout"),
            );
        }
    }

    #[test]
    fn a_small_block_is_left_alone() {
        let layout = Layout::array::<u8>(4096).expect("a valid layout");
        // SAFETY: as above.
        unsafe {
            let block = LargePages.alloc(layout);
            assert!(!block.is_null());
            *block = 7;
            assert_eq!(*block, 7);
            #[cfg(target_os = "linux")]
            if let Some(flags) = flags_at(block as usize) {
                assert!(!flags.split_whitespace().any(|f| f == "hg"), "{flags}");
            }
            LargePages.dealloc(block, layout);
        }
    }
}
