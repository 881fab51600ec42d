//! The memory budget: how many bytes the process holds now, and how many it may hold.
//!
//! A counting wrapper round the system allocator keeps the live total (one relaxed atomic add
//! per allocation), so the budget sees every string, list, shape and stone as it grows, not an
//! estimate of them. Growth is checked in two ways: before a value that can be sized in advance
//! is built (`reserve`: string and list concatenation, ranges, the stone), and after every
//! evaluation step (`over`), which catches what grows by many small pieces. Exceeding the limit
//! is `mgr::eval::memory`, never an allocation failure.
//!
//! The limit is per process: `mgr run --memory-limit` (MiB) sets it; otherwise it comes from the
//! machine (see [`default_limit`]).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::diag::Diagnostic;

/// The system allocator, counting the bytes it holds.
pub struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
/// The limit in bytes; 0 until set or first read (then the machine's default).
static LIMIT: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to `System` unchanged; the counter only observes sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            if new_size >= layout.size() {
                LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// Bytes allocated and not yet freed (0 where the counting allocator is not installed).
pub fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// The limit in bytes.
pub fn limit() -> usize {
    match LIMIT.load(Ordering::Relaxed) {
        0 => {
            let d = default_limit();
            LIMIT.store(d, Ordering::Relaxed);
            d
        }
        l => l,
    }
}

/// Set the limit (bytes; at least 16 MiB, which the interpreter itself needs).
pub fn set_limit(bytes: usize) {
    LIMIT.store(bytes.max(16 << 20), Ordering::Relaxed);
}

/// Bytes still free under the limit.
pub fn remaining() -> usize {
    limit().saturating_sub(live())
}

/// The default limit: three quarters of the machine's memory (or of a container's limit),
/// and under an address-space limit half of what it leaves after the fixed reservations
/// (thread stacks, allocator arenas), so that the budget, not the allocator, says no.
pub fn default_limit() -> usize {
    let mut l = machine_memory().map_or(4 << 30, |m| m / 4 * 3);
    if let Some(c) = cgroup_memory() {
        l = l.min(c / 4 * 3);
    }
    if let Some(a) = address_space_limit() {
        l = l.min(a.saturating_sub(768 << 20) / 2);
    }
    l.max(64 << 20)
}

/// `MemTotal` of /proc/meminfo, in bytes.
fn machine_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// A cgroup v2 memory limit, when one is set.
fn cgroup_memory() -> Option<usize> {
    let text = std::fs::read_to_string("/sys/fs/cgroup/memory.max").ok()?;
    text.trim().parse().ok()
}

/// The soft address-space limit (`ulimit -v`), when one is set.
fn address_space_limit() -> Option<usize> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

pub const CODE: &str = "mgr::eval::memory";

/// The diagnostic for wanting `wanted` more bytes than the budget has left.
pub fn exceeded(what: &str, wanted: usize) -> Diagnostic {
    Diagnostic::error(
        CODE,
        format!(
            "{what} needs {} more memory, but {} of the limit of {} is in use",
            human_bytes(wanted as u64),
            human_bytes(live() as u64),
            human_bytes(limit() as u64),
        ),
    )
    .with_help(raise_help())
}

/// How to raise the limit.
pub fn raise_help() -> String {
    "make the values smaller, or raise the limit with `mgr run --memory-limit MIB` (the default is three quarters of the machine's memory)".into()
}

/// Refuse `wanted` more bytes when the budget cannot take them.
pub fn reserve(what: &str, wanted: usize) -> Result<(), Diagnostic> {
    if wanted > remaining() {
        return Err(exceeded(what, wanted));
    }
    Ok(())
}

/// Whether more is held than the limit allows.
pub fn over() -> bool {
    live() > limit()
}

/// Bytes for people: "72.0 MB", "4.0 GiB".
pub fn human_bytes(b: u64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = b as f64;
    if b >= GIB {
        format!("{:.1} GiB", b / GIB)
    } else if b >= MIB {
        format!("{:.1} MiB", b / MIB)
    } else {
        format!("{:.0} KiB", b / 1024.0)
    }
}
