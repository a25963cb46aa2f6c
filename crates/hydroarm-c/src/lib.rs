//! The C ABI of hydroarm: an opaque arm handle and the real-time functions
//! of the core over caller-owned `double` arrays. The header
//! `include/hydroarm.h` is generated from this crate by cbindgen
//! (`scripts/gen-c-header`) and committed; `include/hydroarm.hpp` is a
//! header-only C++17 wrapper over it.
//!
//! Thin, as the Python binding: conversion (pointers and lengths to
//! slices, results to arrays) and error mapping only. Every number comes
//! from the core; a core error's message is the core's, word for word.
//!
//! Conventions of every exported function (the header states them for C):
//! - it returns a [`HydroarmStatus`] and writes its results through
//!   pointers; on failure the outputs are unspecified and the calling
//!   thread's last error (code and message) is set;
//! - an input array comes with its length, which must equal what the arm
//!   needs (else `HYDROARM_WRONG_LENGTH`, with the core's message); an
//!   output array comes with its capacity, which must be at least the
//!   result's length (else `HYDROARM_BUFFER_TOO_SMALL`), and only the
//!   result's entries are written;
//! - results are written after every input is read: an output may be the
//!   same array as an input;
//! - no panic crosses the boundary (each body runs under `catch_unwind`);
//! - the real-time functions neither allocate on the heap nor block, on
//!   success and on failure (`tests/no_alloc.rs` counts).
// Every exported function takes raw pointers and documents its contract in
// its `# Safety` section; the lint would ask for the same on each.
#![allow(clippy::missing_safety_doc)]
// The core's error is large by design (names stored inline, so that its
// real-time paths do not allocate even when they fail); it is passed on as
// it is.
#![allow(clippy::result_large_err)]

mod arm;
mod hydraulics;
mod realtime;
mod status;

pub use arm::*;
pub use hydraulics::*;
pub use realtime::*;
pub use status::{hydroarm_last_error_message, hydroarm_last_error_status, hydroarm_status_name, HydroarmStatus, HYDROARM_MESSAGE_CAPACITY};

use core::ffi::c_char;
use status::Fail;

/// Major version of the header (and of the library it was made for), equal
/// to the workspace's version (the library does not compile otherwise).
pub const HYDROARM_VERSION_MAJOR: u32 = 0;
/// Minor version (see the ABI policy at the top).
pub const HYDROARM_VERSION_MINOR: u32 = 1;
/// Patch version.
pub const HYDROARM_VERSION_PATCH: u32 = 0;
/// The version as one number, (major << 16) | (minor << 8) | patch: what
/// `hydroarm_version()` returns for the library this header was made for.
pub const HYDROARM_VERSION: u32 = (HYDROARM_VERSION_MAJOR << 16) | (HYDROARM_VERSION_MINOR << 8) | HYDROARM_VERSION_PATCH;

/// Largest number of links (and cylinders) of an arm: the length of the
/// per-cylinder arrays of the result structs.
pub const HYDROARM_MAX_LINKS: usize = 6;
/// Largest n (the slew and six strokes).
pub const HYDROARM_MAX_COORDS: usize = 7;

const fn parse_u32(s: &str) -> u32 {
    let b = s.as_bytes();
    let mut i = 0;
    let mut v = 0;
    while i < b.len() {
        v = v * 10 + (b[i] - b'0') as u32;
        i += 1;
    }
    v
}

// The header's version is the crate's (the workspace's): bumping one without
// the other does not compile.
const _: () = assert!(HYDROARM_VERSION_MAJOR == parse_u32(env!("CARGO_PKG_VERSION_MAJOR")));
const _: () = assert!(HYDROARM_VERSION_MINOR == parse_u32(env!("CARGO_PKG_VERSION_MINOR")));
const _: () = assert!(HYDROARM_VERSION_PATCH == parse_u32(env!("CARGO_PKG_VERSION_PATCH")));
const _: () = assert!(HYDROARM_MAX_LINKS == hydroarm::MAX_LINKS);
const _: () = assert!(HYDROARM_MAX_COORDS == hydroarm::MAX_COORDS);

/// The version of the loaded library, (major << 16) | (minor << 8) | patch.
/// Compare with `HYDROARM_VERSION` of the header the caller was compiled
/// with (the policy at the top): before 1.0 the major and minor parts must
/// be equal and the library's patch at least the header's; from 1.0 the
/// major parts equal and the library's (minor, patch) at least the
/// header's. Never fails.
#[unsafe(no_mangle)]
pub extern "C" fn hydroarm_version() -> u32 {
    HYDROARM_VERSION
}

/// The version of the loaded library as a string, e.g. `"0.1.0"` (static:
/// never free it). Never fails.
#[unsafe(no_mangle)]
pub extern "C" fn hydroarm_version_string() -> *const c_char {
    const V: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    V.as_ptr().cast()
}

/// An input array of `len` entries; NULL is an error.
///
/// # Safety
///
/// `p` is NULL or points to `len` readable, initialised doubles that stay
/// unchanged for the call.
#[inline(always)]
unsafe fn input<'a>(func: &'static str, name: &'static str, p: *const f64, len: usize) -> Result<&'a [f64], Fail> {
    if p.is_null() {
        return Err(Fail::Null(func, name));
    }
    // SAFETY: non-null, and the caller's contract.
    Ok(unsafe { core::slice::from_raw_parts(p, len) })
}

/// An output array of capacity `len` that must hold `needed` entries:
/// checked, not yet written (see `Out::write`).
#[derive(Clone, Copy)]
struct Out {
    p: *mut f64,
    needed: usize,
}

#[inline(always)]
fn output(func: &'static str, name: &'static str, p: *mut f64, len: usize, needed: usize) -> Result<Out, Fail> {
    if p.is_null() {
        return Err(Fail::Null(func, name));
    }
    if len < needed {
        return Err(Fail::TooSmall(func, name, len, needed));
    }
    Ok(Out { p, needed })
}

impl Out {
    /// Writes the result (`values` has `needed` entries).
    ///
    /// # Safety
    ///
    /// The output has at least `needed` writable doubles (checked against
    /// its declared capacity by `output`; the caller vouches for the
    /// capacity). No reference into it is alive.
    #[inline(always)]
    unsafe fn write(self, values: &[f64]) {
        debug_assert_eq!(values.len(), self.needed);
        let n = values.len().min(self.needed);
        // SAFETY: see above; `values` lives in this library's memory, or was
        // read completely before (an input the output aliases).
        unsafe { core::ptr::copy(values.as_ptr(), self.p, n) };
    }
}

/// A required non-null pointer to write one value through.
#[inline(always)]
fn out_ptr<T>(func: &'static str, name: &'static str, p: *mut T) -> Result<*mut T, Fail> {
    if p.is_null() { Err(Fail::Null(func, name)) } else { Ok(p) }
}
