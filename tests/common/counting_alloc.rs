//! A global allocator that counts, per thread, the allocations (and their bytes) made on it:
//! the evidence of the "allocates nothing" obligations. Included only by the `*_alloc` tests
//! (`#[path = "common/counting_alloc.rs"] mod counting_alloc;`), since a binary has one global
//! allocator.
//!
//! The counters are per thread: the test harness's own threads allocate while a test counts
//! (a global counter made these tests flaky), and only the calling thread's allocations are
//! the calls'. `try_with` keeps the allocator usable while a thread's locals are torn down.

// Each test binary uses part of this module.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static CALLS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

fn record(bytes: usize) {
    let _ = CALLS.try_with(|c| c.set(c.get() + 1));
    let _ = BYTES.try_with(|b| b.set(b.get() + bytes));
}

// SAFETY: every method forwards to the system allocator with the caller's arguments; the
// counting touches only thread-local cells.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The allocations (count, bytes) this thread has made so far.
pub fn counts() -> (usize, usize) {
    (
        CALLS.try_with(Cell::get).unwrap_or(0),
        BYTES.try_with(Cell::get).unwrap_or(0),
    )
}

/// The allocations (count, bytes) this thread makes while running `f`.
pub fn allocations_in(f: impl FnOnce()) -> (usize, usize) {
    let (c0, b0) = counts();
    f();
    let (c1, b1) = counts();
    (c1 - c0, b1 - b0)
}

/// The counter counts: an allocation is seen (so that a test of "none" cannot pass vacuously).
pub fn assert_counter_works() {
    let (calls, bytes) = allocations_in(|| {
        std::hint::black_box(vec![0u8; 16]);
    });
    assert!(
        calls >= 1 && bytes >= 16,
        "the counting allocator saw nothing"
    );
}
