//! A `#![no_std]` static library over hydroarm-core built without its
//! default features: what firmware with no operating system links. It
//! builds an arm from an embedded preset (the TOML parsed without `std`)
//! and runs inverse and forward dynamics on it; `scripts/check-no-std`
//! links it into a C program (`main.c`) and compares its numbers with the
//! same library built over the core with `std`.
//!
//! The allocator is the C library's `malloc`: the core's descriptions,
//! names and errors need `alloc`; its real-time functions allocate nothing.
#![no_std]

use core::ffi::{c_char, c_int, CStr};

use hydroarm::{Arm, MAX_COORDS};

#[cfg(not(feature = "std"))]
mod runtime {
    use core::alloc::{GlobalAlloc, Layout};
    use core::ffi::c_void;

    unsafe extern "C" {
        fn aligned_alloc(align: usize, size: usize) -> *mut c_void;
        fn free(ptr: *mut c_void);
        fn abort() -> !;
    }

    /// The C library's heap. `aligned_alloc` wants a size that is a multiple
    /// of the alignment, so the size is rounded up.
    struct Malloc;

    unsafe impl GlobalAlloc for Malloc {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            let align = layout.align().max(core::mem::size_of::<usize>());
            let size = layout.size().div_ceil(align) * align;
            unsafe { aligned_alloc(align, size.max(align)) as *mut u8 }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, _layout: Layout) {
            unsafe { free(ptr as *mut c_void) }
        }
    }

    #[global_allocator]
    static HEAP: Malloc = Malloc;

    /// The precompiled `alloc` names the unwinder's personality routine
    /// even where nothing unwinds (every crate here is built with
    /// panic = "abort", profile `no-std`); on stable Rust, which does not
    /// rebuild the standard crates, firmware supplies this empty one.
    #[unsafe(no_mangle)]
    extern "C" fn rust_eh_personality() {}

    /// Without `std` there is no unwinding: a panic (the core has none on
    /// its real-time paths) stops the program.
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        unsafe { abort() }
    }
}

/// Status codes of [`hydroarm_no_std_dynamics`].
const OK: c_int = 0;
const BAD_ARGUMENT: c_int = 1;
const MODEL_ERROR: c_int = 2;

/// For the preset named `preset` (NUL-terminated): its coordinate count
/// n = K (+1 if it slews) in `*n`, and, for the state (q, q̇, q̈) given as
/// three arrays of n doubles (SI units: rad, m, rad/s, m/s, …), the
/// inverse dynamics τ (N·m, N) written to `tau` and the forward dynamics of
/// that τ written to `qdd_back` (n doubles each). Returns 0, 1 for a bad
/// argument (unknown preset, null pointer), or 2 for a state the
/// mechanism cannot take.
///
/// # Safety
/// `preset` must be a NUL-terminated string; the four arrays must hold n
/// doubles each, where n is what `*n` receives (at most `MAX_COORDS`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_no_std_dynamics(
    preset: *const c_char,
    n: *mut usize,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    tau: *mut f64,
    qdd_back: *mut f64,
) -> c_int {
    if preset.is_null() || n.is_null() || q.is_null() || qd.is_null() || qdd.is_null() || tau.is_null() || qdd_back.is_null() {
        return BAD_ARGUMENT;
    }
    let Ok(name) = unsafe { CStr::from_ptr(preset) }.to_str() else { return BAD_ARGUMENT };
    let Ok(arm) = Arm::preset(name) else { return BAD_ARGUMENT };
    let m = arm.n();
    unsafe { *n = m };
    if m > MAX_COORDS {
        return BAD_ARGUMENT;
    }
    let read = |p: *const f64| unsafe { core::slice::from_raw_parts(p, m) };
    let (q, qd, qdd) = (read(q), read(qd), read(qdd));
    let Ok(t) = arm.inverse_dynamics(q, qd, qdd) else { return MODEL_ERROR };
    let Ok(back) = arm.forward_dynamics(q, qd, &t) else { return MODEL_ERROR };
    unsafe {
        core::slice::from_raw_parts_mut(tau, m).copy_from_slice(t.as_slice());
        core::slice::from_raw_parts_mut(qdd_back, m).copy_from_slice(back.as_slice());
    }
    OK
}
