//! Batches: one state or N states per call, run without the GIL and, for
//! large N, on the process's rayon pool (work stealing over chunks of
//! states).
//!
//! Each argument is a float64 array of shape `(w,)` (one state) or `(N, w)`
//! (a batch); w is the arm's n for states, 3 for targets, 1 for times and
//! pitches. A `(w,)` argument next to batched ones is used for every row.
//! The result has shape `tail` for one state, `(N, *tail)` for a batch.
//!
//! What a failing state does is the caller's choice ([`OnError`]): with
//! `Raise` it stops the batch with the error of the lowest failing index,
//! whatever the thread split, so a batch fails exactly as the loop over its
//! states would; with `Nan` its row is NaN and its entry of a second,
//! uint8 array is the code of the error's class
//! ([`crate::errors::CLASS_NAMES`]; 0 where the state succeeded).

use crate::errors::{code_of, to_pyerr_at, InputError, OptionError};
use hydroarm::{Error, Vector3};
use numpy::{IxDyn, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;
use rayon::prelude::*;
use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};

/// What a batch call returns: the result array, or with [`OnError::Nan`]
/// the tuple `(result, codes)`.
pub type Batch<'py> = PyResult<Bound<'py, PyAny>>;

/// What a batch does with a state that fails (the Python keyword
/// `errors`).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum OnError {
    /// Raise the error of the lowest failing state (`errors="raise"`, the
    /// default).
    Raise,
    /// Fill the failing state's row with NaN and report its error's class
    /// by code (`errors="nan"`).
    Nan,
}

impl OnError {
    /// The keyword `errors`: `None` or `"raise"`, or `"nan"`.
    pub fn parse(errors: Option<&str>) -> PyResult<Self> {
        match errors {
            None | Some("raise") => Ok(OnError::Raise),
            Some("nan") => Ok(OnError::Nan),
            Some(other) => Err(OptionError::new_err(format!("errors must be 'raise' or 'nan', got {other:?}"))),
        }
    }
}

/// An error of one state that knows the code of its Python class.
pub trait Coded {
    /// Index in [`crate::errors::CLASS_NAMES`] (never 0).
    fn code(&self) -> u8;
}

impl Coded for Error {
    fn code(&self) -> u8 {
        code_of(self)
    }
}

/// One argument of a batch call, borrowed from its numpy array.
pub struct Input<'py> {
    name: &'static str,
    array: PyReadonlyArrayDyn<'py, f64>,
    width: usize,
    /// Number of rows; `None` for a single state of shape `(width,)`.
    rows: Option<usize>,
}

impl<'py> Input<'py> {
    /// Borrows `obj` as argument `name`: a C-contiguous, aligned float64
    /// array of shape `(width,)` or `(N, width)`.
    pub fn new(obj: &Bound<'py, PyAny>, name: &'static str, width: usize) -> PyResult<Self> {
        let array: PyReadonlyArrayDyn<'py, f64> = obj.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{name} must be a float64 numpy array of shape ({width},) or (N, {width}), got {}",
                describe(obj)
            ))
        })?;
        let shape = array.shape().to_vec();
        let rows = match shape.as_slice() {
            [w] if *w == width => None,
            [n, w] if *w == width => Some(*n),
            _ => {
                return Err(InputError::new_err(format!(
                    "{name} must have shape ({width},) or (N, {width}), got {shape:?}"
                )));
            }
        };
        if !array.is_c_contiguous() {
            return Err(InputError::new_err(format!("{name} must be C-contiguous")));
        }
        // numpy allows float64 arrays at odd addresses; a slice may not.
        if !array.is_aligned() {
            return Err(InputError::new_err(format!("{name} must be aligned (its data at a multiple of 8 bytes)")));
        }
        Ok(Input { name, array, width, rows })
    }

    /// One value of shape `(width,)` (not a batch), copied out.
    pub fn single(obj: &Bound<'py, PyAny>, name: &'static str, width: usize) -> PyResult<Vec<f64>> {
        let inp = Self::new(obj, name, width)?;
        if inp.rows.is_some() {
            return Err(InputError::new_err(format!("{name} must have shape ({width},)")));
        }
        Ok(inp.view().row(0).to_vec())
    }

    /// Number of rows of a batch, `None` for a single state.
    pub fn rows(&self) -> Option<usize> {
        self.rows
    }

    pub(crate) fn view(&self) -> View<'_> {
        View {
            data: self.array.as_slice().expect("checked C-contiguous"),
            width: self.width,
            stride: if self.rows.is_none_or(|n| n == 1) { 0 } else { self.width },
        }
    }
}

fn describe(obj: &Bound<'_, PyAny>) -> String {
    if let Ok(dtype) = obj.getattr("dtype") {
        format!("an array of dtype {dtype}")
    } else {
        obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
    }
}

/// A GIL-free view of an [`Input`]: row `i` of a batch, or the one state
/// for every `i`.
#[derive(Clone, Copy)]
pub struct View<'a> {
    data: &'a [f64],
    width: usize,
    stride: usize,
}

impl View<'_> {
    /// Row `i` (the single state where the input is not batched).
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.stride..i * self.stride + self.width]
    }
    /// Row `i` as a 3-vector (inputs of width 3: targets).
    #[inline]
    pub fn vec3(&self, i: usize) -> Vector3 {
        Vector3::from_row_slice(self.row(i))
    }
    /// Row `i`'s one value (inputs of width 1: times, pitches).
    #[inline]
    pub fn scalar(&self, i: usize) -> f64 {
        self.row(i)[0]
    }
}

/// Works out the batch size of `inputs` and whether the call is batched.
fn batch_size(inputs: &[&Input<'_>]) -> PyResult<(usize, bool)> {
    let mut n: Option<usize> = None;
    let mut batched = false;
    for inp in inputs {
        if let Some(r) = inp.rows {
            batched = true;
            match n {
                None => n = Some(r),
                Some(m) if m == r => {}
                // A batch of one is used for every row, as numpy would
                // broadcast it.
                Some(1) => n = Some(r),
                Some(m) if r == 1 => n = Some(m),
                Some(m) => {
                    let shapes: Vec<String> = inputs
                        .iter()
                        .map(|i| match i.rows {
                            Some(r) => format!("{} ({r}, {})", i.name, i.width),
                            None => format!("{} ({},)", i.name, i.width),
                        })
                        .collect();
                    return Err(InputError::new_err(format!(
                        "batch sizes differ ({m} vs {r}): {}",
                        shapes.join(", ")
                    )));
                }
            }
        }
    }
    Ok((n.unwrap_or(1), batched))
}

/// Runs `f(views, i, out)` for every state `i` of the batch made of
/// `inputs`, writing `out` (the state's `tail`-shaped result, flattened in
/// C order) into a new array. `what` names the result for the non-finite
/// guard. The work runs with the GIL released, on the rayon pool for a
/// large batch (see [`pool`]).
pub fn run<'py, F>(
    py: Python<'py>,
    what: &'static str,
    inputs: &[&Input<'py>],
    tail: &[usize],
    on_error: OnError,
    f: F,
) -> Batch<'py>
where
    F: Fn(&[View<'_>], usize, &mut [f64]) -> hydroarm::Result<()> + Sync,
{
    run_with(py, what, inputs, tail, on_error, f, to_pyerr_at)
}

/// As [`run`], for a per-state function whose error is not only a core
/// error (`E`, built from one for the non-finite guard): `map` turns the
/// error of the lowest failing state into the Python exception, given
/// `("state", i)` for a batch and `None` for one state.
pub fn run_with<'py, E, F, M>(
    py: Python<'py>,
    what: &'static str,
    inputs: &[&Input<'py>],
    tail: &[usize],
    on_error: OnError,
    f: F,
    map: M,
) -> Batch<'py>
where
    E: From<Error> + Coded + Send,
    F: Fn(&[View<'_>], usize, &mut [f64]) -> Result<(), E> + Sync,
    M: FnOnce(Python<'py>, E, Option<(&str, usize)>) -> PyErr,
{
    let (n, batched) = batch_size(inputs)?;
    let k: usize = tail.iter().product();
    let mut dims = Vec::with_capacity(tail.len() + 1);
    if batched {
        dims.push(n);
    }
    dims.extend_from_slice(tail);
    let out = PyArrayDyn::<f64>::zeros(py, IxDyn(&dims), false);
    let nan = on_error == OnError::Nan;
    // The codes exist only where asked for: a raising batch allocates
    // nothing beyond its result.
    let codes = nan.then(|| PyArrayDyn::<u8>::zeros(py, IxDyn(if batched { &dims[..1] } else { &[] }), false));
    {
        let mut rw = out.readwrite();
        let slots = rw.as_slice_mut().expect("a new array is contiguous");
        let mut code_rw = codes.as_ref().map(|c| c.readwrite());
        let code_slots: &mut [u8] = match code_rw.as_mut() {
            Some(c) => c.as_slice_mut().expect("a new array is contiguous"),
            None => &mut [],
        };
        let views: Vec<View<'_>> = inputs.iter().map(|i| i.view()).collect();
        let result = py.detach(|| fill(n, k, &views, slots, code_slots, nan, what, &f));
        if let Err((i, e)) = result {
            return Err(map(py, e, batched.then_some(("state", i))));
        }
    }
    match codes {
        Some(c) => (out, c).into_bound_py_any(py),
        None => Ok(out.into_any()),
    }
}

/// States per rayon task: about 0.1 ms of inverse dynamics, small enough
/// for work stealing to even out the threads, large enough that a task's
/// scheduling (≈ 1 µs) costs under 1 %.
const CHUNK: usize = 1024;

/// Batches of fewer states run on the calling thread: handing them to the
/// pool costs more than a second thread saves.
const MIN_PARALLEL: usize = 4 * CHUNK;

/// The process's pool, with the id of the process that built it.
struct Pool {
    pid: u32,
    pool: rayon::ThreadPool,
}

/// The one rayon pool of this process (`None` where it cannot be built:
/// the batch then runs on the calling thread). Its size is rayon's default:
/// `RAYON_NUM_THREADS` if set, else the cores this process may run on
/// (affinity and cgroup quota included). Built on the first large batch and
/// kept; any number of Python threads may submit to it at once, each
/// waiting for its own batch.
///
/// Why not rayon's global pool: a process forked from one whose pool runs
/// (Python's `multiprocessing` with "fork") has its memory but none of its
/// threads, and a job sent there would wait forever. The pool is therefore
/// keyed by process id: a forked child builds its own, and the parent's,
/// whose threads do not exist in the child, is leaked there.
fn pool() -> Option<&'static rayon::ThreadPool> {
    static POOL: AtomicPtr<Pool> = AtomicPtr::new(std::ptr::null_mut());
    let pid = std::process::id();
    loop {
        let cur = POOL.load(Ordering::Acquire);
        // SAFETY: a non-null pointer in POOL came from `Box::into_raw`
        // below and is never freed (leaked when replaced).
        if let Some(p) = unsafe { cur.as_ref() }
            && p.pid == pid
        {
            return Some(&p.pool);
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("hydroarm-{i}"))
            .build()
            .ok()?;
        let new = Box::into_raw(Box::new(Pool { pid, pool }));
        match POOL.compare_exchange(cur, new, Ordering::AcqRel, Ordering::Acquire) {
            // SAFETY: just stored; never freed.
            Ok(_) => return Some(unsafe { &(*new).pool }),
            // Another thread of this process built one first: use that
            // (next turn of the loop), dropping ours (its threads exist
            // here, so it shuts down cleanly).
            // SAFETY: `new` was not published.
            Err(_) => drop(unsafe { Box::from_raw(new) }),
        }
    }
}

/// Fills `out` (n rows of k) and, where `nan`, `codes` (n entries).
///
/// Each state is computed alone, from its own rows, by the same code
/// whatever thread runs it: the result is the same to the bit for any
/// number of threads. With `Raise` the error returned is the lowest failing
/// index's, as a loop over the states would find it; states past the
/// lowest failure found so far are skipped.
#[allow(clippy::too_many_arguments)]
fn fill<E, F>(
    n: usize,
    k: usize,
    views: &[View<'_>],
    out: &mut [f64],
    codes: &mut [u8],
    nan: bool,
    what: &'static str,
    f: &F,
) -> Result<(), (usize, E)>
where
    E: From<Error> + Coded + Send,
    F: Fn(&[View<'_>], usize, &mut [f64]) -> Result<(), E> + Sync,
{
    // The lowest failing index found so far, by any thread: rows above it
    // need not be computed (when the batch raises).
    let first_bad = AtomicUsize::new(usize::MAX);
    let chunk_range = |start: usize, out: &mut [f64], codes: &mut [u8]| -> Result<(), (usize, E)> {
        for (j, slot) in out.chunks_exact_mut(k).enumerate() {
            let i = start + j;
            if i > first_bad.load(Ordering::Relaxed) {
                break;
            }
            let r = f(views, i, slot).and_then(|()| {
                if slot.iter().all(|x| x.is_finite()) {
                    Ok(())
                } else {
                    Err(E::from(Error::NonFiniteResult { what }))
                }
            });
            match r {
                Ok(()) => {}
                Err(e) if nan => {
                    slot.fill(f64::NAN);
                    codes[j] = e.code();
                }
                Err(e) => {
                    first_bad.fetch_min(i, Ordering::Relaxed);
                    return Err((i, e));
                }
            }
        }
        Ok(())
    };
    if k == 0 || n == 0 {
        return Ok(());
    }
    let pool = if n < MIN_PARALLEL { None } else { pool().filter(|p| p.current_num_threads() > 1) };
    let Some(pool) = pool else {
        return chunk_range(0, out, codes);
    };
    let run = |(c, (part, codes)): (usize, (&mut [f64], &mut [u8]))| chunk_range(c * CHUNK, part, codes);
    pool.install(|| {
        if nan {
            // No state fails the batch here: a failure is a NaN row and a code.
            out.par_chunks_mut(CHUNK * k).zip(codes.par_chunks_mut(CHUNK)).enumerate().try_for_each(run)
        } else {
            // The lowest of the chunks' first failures.
            let no_codes = || &mut [][..];
            out.par_chunks_mut(CHUNK * k)
                .map(|part| (part, no_codes()))
                .enumerate()
                .map(run)
                .filter_map(Result::err)
                .min_by_key(|(i, _)| *i)
                .map_or(Ok(()), Err)
        }
    })
}
