//! The opaque arm handle: creating it (a preset, a description file, a
//! description string), freeing it, and what it knows of itself (sizes,
//! names, limits). None of these is real-time: creating a handle
//! allocates, and so may the queries' failures.

use crate::status::{guard, Fail, HydroarmStatus};
use crate::{out_ptr, output};
use core::ffi::{c_char, CStr};
use hydroarm::Arm;

/// An arm: a validated description, compiled. Opaque; made by one of the
/// `hydroarm_arm_from_*` functions and freed by `hydroarm_arm_free`. It is
/// immutable after creation: every other function takes it as `const`, and
/// one handle may be used by several threads at once.
pub struct HydroarmArm {
    pub(crate) arm: Arm,
    /// Entries of each kind of [`hydroarm_arm_count`], and their names.
    names: [Vec<std::ffi::CString>; KINDS],
}

/// Kind of `hydroarm_arm_count` and `hydroarm_arm_name`: the active
/// coordinates q (n entries: the slew angle if the arm slews, then each
/// stroke), e.g. `theta1`, `d4`.
pub const HYDROARM_COORDINATES: u32 = 0;
/// Kind: the cylinders (K, link order; also the number of links and loops).
pub const HYDROARM_CYLINDERS: u32 = 1;
/// Kind: the dependent coordinates z (the entries of `hydroarm_closure` and
/// of the multipliers of `hydroarm_constraint_forces`).
pub const HYDROARM_DEPENDENT: u32 = 2;
/// Kind: the pins of the loops (the rows of `hydroarm_pin_forces`).
pub const HYDROARM_PINS: u32 = 3;
/// Kind: the named points of the arm.
pub const HYDROARM_POINTS: u32 = 4;
/// Kind: the triangles of the loops (their transmission angles).
pub const HYDROARM_TRIANGLES: u32 = 5;
const KINDS: usize = 6;

impl HydroarmArm {
    fn new(arm: Arm) -> Result<Box<HydroarmArm>, Fail> {
        let cstrings = |v: Vec<String>| -> Result<Vec<std::ffi::CString>, Fail> {
            v.into_iter()
                .map(|s| std::ffi::CString::new(s).map_err(|_| Fail::Arg(HydroarmStatus::HYDROARM_INVALID_DESCRIPTION, "hydroarm_arm", "a name", "contains a NUL byte")))
                .collect()
        };
        let names = [
            cstrings(arm.coordinate_names().to_vec())?,
            cstrings(arm.cylinder_names().to_vec())?,
            cstrings(arm.dependent_names())?,
            cstrings(arm.pin_names().map(str::to_owned).collect())?,
            cstrings(arm.point_names().map(str::to_owned).collect())?,
            cstrings(arm.triangle_names())?,
        ];
        Ok(Box::new(HydroarmArm { arm, names }))
    }
}

/// The handle behind a pointer; NULL is an error.
///
/// # Safety
///
/// `p` is NULL or a live handle.
#[inline(always)]
pub(crate) unsafe fn handle<'a>(func: &'static str, p: *const HydroarmArm) -> Result<&'a HydroarmArm, Fail> {
    // SAFETY: the caller's contract.
    unsafe { p.as_ref() }.ok_or(Fail::Null(func, "arm"))
}

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
///
/// `p` is NULL or a NUL-terminated string.
unsafe fn string<'a>(func: &'static str, name: &'static str, p: *const c_char) -> Result<&'a str, Fail> {
    if p.is_null() {
        return Err(Fail::Null(func, name));
    }
    // SAFETY: the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| Fail::Arg(HydroarmStatus::HYDROARM_INVALID_ARGUMENT, func, name, "is not UTF-8"))
}

/// Stores a new handle in `*out` (NULL there on failure).
///
/// # Safety
///
/// `out` is NULL or writable.
unsafe fn create(func: &'static str, out: *mut *mut HydroarmArm, make: impl FnOnce() -> Result<Arm, Fail>) -> HydroarmStatus {
    guard(func, || {
        let out = out_ptr(func, "out", out)?;
        // SAFETY: non-null, writable (caller's contract).
        unsafe { *out = core::ptr::null_mut() };
        let h = HydroarmArm::new(make()?)?;
        // SAFETY: as above.
        unsafe { *out = Box::into_raw(h) };
        Ok(())
    })
}

/// Creates the arm of a shipped preset by name: `"my-hoan-2019"` (the
/// paper's arm), `"compact-excavator"`, `"patu-655-crane"`. On success
/// `*out` is the new handle (free it with `hydroarm_arm_free`); on failure
/// it is NULL. Errors: `HYDROARM_UNKNOWN_NAME` for a name that is no
/// preset (the message lists the presets).
///
/// # Safety
///
/// `name` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_from_preset(name: *const c_char, out: *mut *mut HydroarmArm) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_from_preset";
    // SAFETY: the caller's contract.
    unsafe {
        create(F, out, || {
            let name = string(F, "name", name)?;
            Arm::preset(name).map_err(|e| match hydroarm::presets::text(name) {
                // The core reports an unknown preset as an invalid
                // description (field "preset"); in C it is an unknown name,
                // with the core's message.
                None => Fail::Coded(HydroarmStatus::HYDROARM_UNKNOWN_NAME, e),
                Some(_) => Fail::Core(e),
            })
        })
    }
}

/// Loads an arm from a description file, `.toml` or `.json` (by its
/// extension; `path` in the platform's encoding, UTF-8). Errors:
/// `HYDROARM_FILE_ERROR` (cannot read, unknown extension, does not parse),
/// `HYDROARM_INVALID_DESCRIPTION` (breaks a rule; the message names the
/// field).
///
/// # Safety
///
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_load(path: *const c_char, out: *mut *mut HydroarmArm) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_load";
    // SAFETY: the caller's contract.
    unsafe { create(F, out, || Ok(Arm::load(string(F, "path", path)?)?)) }
}

/// Builds an arm from a TOML description (the text of a description file).
/// Errors as `hydroarm_arm_load`.
///
/// # Safety
///
/// `text` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_from_toml(text: *const c_char, out: *mut *mut HydroarmArm) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_from_toml";
    // SAFETY: the caller's contract.
    unsafe { create(F, out, || Ok(Arm::from_toml_str(string(F, "text", text)?)?)) }
}

/// Builds an arm from a JSON description. Errors as `hydroarm_arm_load`.
///
/// # Safety
///
/// `text` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_from_json(text: *const c_char, out: *mut *mut HydroarmArm) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_from_json";
    // SAFETY: the caller's contract.
    unsafe { create(F, out, || Ok(Arm::from_json_str(string(F, "text", text)?)?)) }
}

/// Frees a handle (NULL: nothing). No call on it may run at the same time
/// or follow. Never fails.
///
/// # Safety
///
/// `arm` is NULL or a handle of `hydroarm_arm_from_*` not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_free(arm: *mut HydroarmArm) {
    if !arm.is_null() {
        // Dropping plain data cannot panic; catch it anyway, never unwind.
        // SAFETY: the caller's contract: a live handle from Box::into_raw.
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(unsafe { Box::from_raw(arm) })));
    }
}

/// `*count` = the number of entries of a kind (`HYDROARM_COORDINATES`:
/// n, `HYDROARM_CYLINDERS`: K, `HYDROARM_DEPENDENT`, `HYDROARM_PINS`,
/// `HYDROARM_POINTS`, `HYDROARM_TRIANGLES`): the lengths of the arrays the
/// other functions take and fill. Errors: `HYDROARM_INVALID_ARGUMENT` for
/// an unknown kind.
///
/// # Safety
///
/// `arm` is NULL or a live handle; `count` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_count(arm: *const HydroarmArm, kind: u32, count: *mut usize) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_count";
    guard(F, || {
        // SAFETY: the caller's contract.
        let h = unsafe { handle(F, arm) }?;
        let count = out_ptr(F, "count", count)?;
        let names = names_of(F, h, kind)?;
        // SAFETY: non-null, writable.
        unsafe { *count = names.len() };
        Ok(())
    })
}

fn names_of<'a>(func: &'static str, h: &'a HydroarmArm, kind: u32) -> Result<&'a [std::ffi::CString], Fail> {
    h.names
        .get(kind as usize)
        .map(Vec::as_slice)
        .ok_or(Fail::Arg(HydroarmStatus::HYDROARM_INVALID_ARGUMENT, func, "kind", "is not one of HYDROARM_COORDINATES ... HYDROARM_TRIANGLES"))
}

/// The name of entry `index` of a kind (see `hydroarm_arm_count`), copied
/// NUL-terminated into `buf` of `buf_len` bytes; `*name_len` (if
/// `name_len` is not NULL) = its length without the NUL, also when `buf`
/// is too small. `buf` may be NULL with `buf_len` 0 to ask for the length
/// alone. Errors: `HYDROARM_INVALID_ARGUMENT` (unknown kind, index ≥ the
/// count), `HYDROARM_BUFFER_TOO_SMALL` (`buf_len` ≤ the name's length:
/// nothing written to `buf`).
///
/// # Safety
///
/// `arm` is NULL or a live handle; `buf` is NULL or has `buf_len`
/// writable bytes; `name_len` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_name(arm: *const HydroarmArm, kind: u32, index: usize, buf: *mut c_char, buf_len: usize, name_len: *mut usize) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_name";
    guard(F, || {
        // SAFETY: the caller's contract.
        let h = unsafe { handle(F, arm) }?;
        let name = names_of(F, h, kind)?
            .get(index)
            .ok_or(Fail::Arg(HydroarmStatus::HYDROARM_INVALID_ARGUMENT, F, "index", "is not below the count of its kind"))?
            .as_bytes_with_nul();
        if !name_len.is_null() {
            // SAFETY: non-null, writable.
            unsafe { *name_len = name.len() - 1 };
        }
        if buf.is_null() && buf_len == 0 {
            return Ok(());
        }
        let buf = out_ptr(F, "buf", buf)?;
        if buf_len < name.len() {
            return Err(Fail::TooSmall(F, "buf", buf_len, name.len()));
        }
        // SAFETY: buf has buf_len ≥ name.len() writable bytes.
        unsafe { core::ptr::copy_nonoverlapping(name.as_ptr(), buf.cast::<u8>(), name.len()) };
        Ok(())
    })
}

/// `*slews` = whether q starts with a slew angle; `*has_hydraulics` =
/// whether the arm has hydraulic data (the `hydroarm_hydraulic_*`
/// functions need it). Either pointer may be NULL.
///
/// # Safety
///
/// `arm` is NULL or a live handle; the others NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_flags(arm: *const HydroarmArm, slews: *mut bool, has_hydraulics: *mut bool) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_flags";
    guard(F, || {
        // SAFETY: the caller's contract.
        let h = unsafe { handle(F, arm) }?;
        // SAFETY: each NULL or writable.
        unsafe {
            if let Some(s) = slews.as_mut() {
                *s = h.arm.slews();
            }
            if let Some(s) = has_hydraulics.as_mut() {
                *s = h.arm.has_hydraulics();
            }
        }
        Ok(())
    })
}

/// The lower and upper limits of q's entries (rad, m; the slew's are
/// ±infinity where it turns freely): `lower` and `upper` of capacity ≥ n.
///
/// # Safety
///
/// `arm` is NULL or a live handle; `lower`, `upper` NULL or with their
/// capacity of writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_arm_limits(arm: *const HydroarmArm, lower: *mut f64, lower_len: usize, upper: *mut f64, upper_len: usize) -> HydroarmStatus {
    const F: &str = "hydroarm_arm_limits";
    guard(F, || {
        // SAFETY: the caller's contract.
        let h = unsafe { handle(F, arm) }?;
        let n = h.arm.n();
        let lo = output(F, "lower", lower, lower_len, n)?;
        let hi = output(F, "upper", upper, upper_len, n)?;
        let (mut l, mut u) = ([0.0; hydroarm::MAX_COORDS], [0.0; hydroarm::MAX_COORDS]);
        for i in 0..n {
            (l[i], u[i]) = h.arm.coordinate_limits(i).unwrap_or((f64::NAN, f64::NAN));
        }
        // SAFETY: checked capacities.
        unsafe {
            lo.write(&l[..n]);
            hi.write(&u[..n]);
        }
        Ok(())
    })
}
