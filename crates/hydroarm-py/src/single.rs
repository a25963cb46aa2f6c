//! One state per call, the lean way: the native half of the Python API's
//! fast path for real-time calls (`Arm.inverse_dynamics(q, qd, qdd)` on one
//! state, and its kin).
//!
//! A `*_one` method takes its arguments as the user gave them and reads
//! only what it can read exactly and cheaply: a float64 ndarray of shape
//! `(n,)` (native byte order, aligned, contiguous, exactly `ndarray`), or a
//! list or tuple of n Python `float`s and `int`s (exactly those types; an
//! int in i64's range). Anything else, and every failure of the state (a
//! core error, a non-finite result), returns `None`: the Python wrapper
//! then takes its general path, which converts, checks and raises as it
//! always has. So this path changes no error and no message; it answers
//! only the calls that succeed, with the same numbers (the same kernel as
//! the batch, on the same f64 values: numpy converts such a list to exactly
//! these).
//!
//! Why: one state costs the core 0.1–0.3 µs, and the general path spent
//! several times that on conversions (`np.asarray` per argument, shape
//! checks in Python, numpy's borrow bookkeeping, a batch of one). The GIL
//! is kept: releasing and re-taking it costs about as much as the state.

use hydroarm::MAX_COORDS;
use numpy::{IxDyn, PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyList, PyTuple};

/// The largest result of one state: an n × n matrix.
const MAX_OUT: usize = MAX_COORDS * MAX_COORDS;

/// `f(rows, out)` on one state read from `args` (each of width `n`), as a
/// new float64 array of shape `tail` (one or two axes); `None` where an
/// argument is not of a form read here, or the state fails (see the module
/// doc). `f` is the batch's per-state kernel.
pub fn one<'py, const A: usize>(
    py: Python<'py>,
    n: usize,
    args: [&Bound<'py, PyAny>; A],
    tail: &[usize],
    f: impl FnOnce([&[f64]; A], &mut [f64]) -> hydroarm::Result<()>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let mut bufs = [[0.0; MAX_COORDS]; A];
    for (buf, obj) in bufs.iter_mut().zip(args) {
        if n > MAX_COORDS || !read(obj, &mut buf[..n]) {
            return Ok(None);
        }
    }
    let rows: [&[f64]; A] = std::array::from_fn(|j| &bufs[j][..n]);
    let len: usize = tail.iter().product();
    let mut out = [0.0; MAX_OUT];
    let Some(slot) = out.get_mut(..len) else {
        return Ok(None);
    };
    // The batch's guard, so that what passes here is what passes there.
    if f(rows, slot).is_err() || !slot.iter().all(|x| x.is_finite()) {
        return Ok(None);
    }
    // SAFETY: a new C-ordered array of `len` elements, which are all
    // written (from `slot`, `len` long) before Python or anything else
    // sees the array.
    unsafe {
        let arr = PyArrayDyn::<f64>::new(py, IxDyn(tail), false);
        std::ptr::copy_nonoverlapping(slot.as_ptr(), arr.data(), len);
        Ok(Some(arr.into_any()))
    }
}

/// Reads one state of `out.len()` entries from `obj` into `out`; false
/// where `obj` is not of a form read here (see the module doc).
fn read(obj: &Bound<'_, PyAny>, out: &mut [f64]) -> bool {
    if let Ok(a) = obj.cast_exact::<PyArray1<f64>>() {
        if a.len() != out.len() || !a.is_c_contiguous() || !a.is_aligned() {
            return false;
        }
        // SAFETY: aligned, contiguous, of out.len() f64 (checked above). The
        // values are copied at once while this thread holds the GIL, as
        // rust-numpy's own `to_vec` copies without taking a borrow; no
        // reference to the array's memory outlives this statement.
        return match unsafe { a.as_slice() } {
            Ok(s) => {
                out.copy_from_slice(s);
                true
            }
            Err(_) => false,
        };
    }
    if let Ok(l) = obj.cast_exact::<PyList>() {
        return l.len() == out.len() && out.iter_mut().zip(l.iter()).all(|(o, x)| number(&x, o));
    }
    if let Ok(t) = obj.cast_exact::<PyTuple>() {
        return t.len() == out.len() && out.iter_mut().zip(t.iter()).all(|(o, x)| number(&x, o));
    }
    false
}

/// One entry of a list or tuple: an exact `float`, or an exact `int` in
/// i64's range (rounded to the nearest f64, as numpy converts it); false
/// for anything else (bools, numpy scalars, subclasses: the general path's).
fn number(x: &Bound<'_, PyAny>, out: &mut f64) -> bool {
    if let Ok(f) = x.cast_exact::<PyFloat>() {
        *out = f.value();
        true
    } else if x.is_exact_instance_of::<PyInt>() {
        match x.extract::<i64>() {
            Ok(i) => {
                *out = i as f64;
                true
            }
            Err(_) => false,
        }
    } else {
        false
    }
}
