//! Status codes, the per-thread last error, and the guard every exported
//! function runs its body in (no panic crosses the boundary).
//!
//! The message of a failing call is formatted into a fixed buffer of the
//! calling thread (no heap, no thread-exit destructor), so that a failing
//! real-time call (a dead point in a control loop) allocates nothing
//! either; a message longer than the buffer is cut on a character boundary.

use core::cell::RefCell;
use core::ffi::{c_char, c_int};
use core::fmt::{self, Write};
use hydroarm::Error;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a call returned. `HYDROARM_OK` (0) is success; every other code
/// leaves the outputs unspecified and sets the calling thread's last error
/// message (`hydroarm_last_error_message`). Codes are stable: a code keeps
/// its number in every later version, and new codes are only appended.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HydroarmStatus {
    /// Success.
    HYDROARM_OK = 0,
    /// A required pointer argument (a handle, an array, a string, an output)
    /// is NULL.
    HYDROARM_NULL_POINTER = 1,
    /// An input array has the wrong number of entries for this arm (e.g. q
    /// of length 3 for an arm with n = 4).
    HYDROARM_WRONG_LENGTH = 2,
    /// An output array (or string buffer) is shorter than the result.
    HYDROARM_BUFFER_TOO_SMALL = 3,
    /// An input is NaN or infinite, a string is not UTF-8, or an index or
    /// kind argument is out of range.
    HYDROARM_INVALID_ARGUMENT = 4,
    /// A description (file, string) or one of its parameters breaks a rule.
    HYDROARM_INVALID_DESCRIPTION = 5,
    /// A description file cannot be read, has an unknown extension, or does
    /// not parse.
    HYDROARM_FILE_ERROR = 6,
    /// An unknown name: a preset name that does not exist.
    HYDROARM_UNKNOWN_NAME = 7,
    /// A stroke is outside the range over which its loop can close at all.
    HYDROARM_OUT_OF_ASSEMBLY = 8,
    /// A loop is inside its dead-point margin (|sin mu| below the margin):
    /// rates and forces are unbounded there.
    HYDROARM_DEAD_POINT = 9,
    /// An inverse-kinematics target has no solution.
    HYDROARM_UNREACHABLE = 10,
    /// A numerical failure: a solve did not converge, a matrix is not
    /// positive definite, or a result overflowed.
    HYDROARM_NUMERICAL = 11,
    /// An option is invalid, or the call needs data the arm does not have
    /// (hydraulic functions on an arm without hydraulic data).
    HYDROARM_INVALID_OPTION = 12,
    /// The library panicked (a bug): the panic was caught at the boundary.
    HYDROARM_PANIC = 13,
    /// An error of a kind this version of the ABI has no code for.
    HYDROARM_OTHER_ERROR = 14,
}

use HydroarmStatus::*;

/// The coarse code of a core error: the one place where the core's error
/// variants meet the C codes.
pub(crate) fn code_of(e: &Error) -> HydroarmStatus {
    match e {
        Error::InvalidParameter { .. } | Error::InconsistentParameters { .. } | Error::InvalidDescription { .. } => HYDROARM_INVALID_DESCRIPTION,
        Error::ParameterFile(_) => HYDROARM_FILE_ERROR,
        Error::NonFinite { .. } => HYDROARM_INVALID_ARGUMENT,
        Error::WrongLength { .. } => HYDROARM_WRONG_LENGTH,
        Error::UnknownName { .. } => HYDROARM_UNKNOWN_NAME,
        Error::OutOfAssembly { .. } => HYDROARM_OUT_OF_ASSEMBLY,
        Error::DeadPoint { .. } => HYDROARM_DEAD_POINT,
        Error::Unreachable { .. } => HYDROARM_UNREACHABLE,
        Error::NotConverged { .. } | Error::NotPositiveDefinite { .. } | Error::NonFiniteResult { .. } => HYDROARM_NUMERICAL,
        Error::InvalidOption { .. } => HYDROARM_INVALID_OPTION,
        // The core's enum is non-exhaustive: a variant added later still
        // fails with a code and its message.
        _ => HYDROARM_OTHER_ERROR,
    }
}

/// Why a call failed: the core's error (its message is the core's, word for
/// word), or one the boundary itself finds.
pub(crate) enum Fail {
    /// The core's error.
    Core(Error),
    /// The core's error (and message) under another code than its
    /// variant's.
    Coded(HydroarmStatus, Error),
    /// A required pointer is NULL: (function, argument).
    Null(&'static str, &'static str),
    /// An output is too short: (function, argument, its length, the
    /// length the result needs).
    TooSmall(&'static str, &'static str, usize, usize),
    /// Another argument error found at the boundary: (code, function,
    /// argument, what is wrong with it).
    Arg(HydroarmStatus, &'static str, &'static str, &'static str),
}

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        Fail::Core(e)
    }
}

impl Fail {
    fn code(&self) -> HydroarmStatus {
        match self {
            Fail::Core(e) => code_of(e),
            Fail::Coded(code, _) => *code,
            Fail::Null(..) => HYDROARM_NULL_POINTER,
            Fail::TooSmall(..) => HYDROARM_BUFFER_TOO_SMALL,
            Fail::Arg(code, ..) => *code,
        }
    }
}

impl fmt::Display for Fail {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fail::Core(e) | Fail::Coded(_, e) => write!(f, "{e}"),
            Fail::Null(func, arg) => write!(f, "{func}: {arg} is NULL"),
            Fail::TooSmall(func, arg, len, needed) => write!(f, "{func}: output {arg} has {len} entries; the result needs {needed}"),
            Fail::Arg(_, func, arg, what) => write!(f, "{func}: {arg} {what}"),
        }
    }
}

/// Longest message kept, bytes (without the terminating NUL): a buffer of
/// `HYDROARM_MESSAGE_CAPACITY + 1` bytes holds any message whole.
pub const HYDROARM_MESSAGE_CAPACITY: usize = 4095;

/// The calling thread's last error: its code and message.
struct LastError {
    status: HydroarmStatus,
    buf: [u8; HYDROARM_MESSAGE_CAPACITY],
    len: usize,
}

// A const initialiser and a type without a destructor: the first access of a
// thread neither allocates nor registers a thread-exit destructor.
thread_local! {
    static LAST: RefCell<LastError> = const { RefCell::new(LastError { status: HYDROARM_OK, buf: [0; HYDROARM_MESSAGE_CAPACITY], len: 0 }) };
}

/// Appends to the buffer what fits, cut on a character boundary.
struct Cut<'a> {
    buf: &'a mut [u8; HYDROARM_MESSAGE_CAPACITY],
    len: usize,
}

impl Write for Cut<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = HYDROARM_MESSAGE_CAPACITY - self.len;
        let mut end = s.len().min(room);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        self.buf[self.len..self.len + end].copy_from_slice(&s.as_bytes()[..end]);
        self.len += end;
        // Keep going (the rest is dropped): a cut message is still a message.
        Ok(())
    }
}

/// Records a failure as the thread's last error and returns its code.
fn record(status: HydroarmStatus, msg: fmt::Arguments<'_>) -> HydroarmStatus {
    // A thread being torn down has no last error any more: the code still
    // goes back.
    let _ = LAST.try_with(|last| {
        if let Ok(mut last) = last.try_borrow_mut() {
            let last = &mut *last;
            let mut w = Cut { buf: &mut last.buf, len: 0 };
            let _ = w.write_fmt(msg);
            last.len = w.len;
            last.status = status;
        }
    });
    status
}

/// Runs an exported function's body: success is `HYDROARM_OK` (the last
/// error is left as it was, so the success path touches no thread-local),
/// a failure records its message and returns its code, and a panic is
/// caught here and returned as `HYDROARM_PANIC`.
#[inline(always)]
pub(crate) fn guard(func: &'static str, body: impl FnOnce() -> Result<(), Fail>) -> HydroarmStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => HYDROARM_OK,
        Ok(Err(fail)) => failed(&fail),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .copied()
                .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
                .unwrap_or("(no message)");
            record(HYDROARM_PANIC, format_args!("{func}: panicked (a bug of hydroarm; please report it): {what}"))
        }
    }
}

#[cold]
#[inline(never)]
fn failed(fail: &Fail) -> HydroarmStatus {
    record(fail.code(), format_args!("{fail}"))
}

/// The message of the last call on this thread that failed (UTF-8,
/// NUL-terminated), copied into `buf` of `buf_len` bytes and cut to fit on
/// a character boundary. Returns the full message's length in bytes
/// (without the NUL), as `snprintf` does: call with `buf` NULL and
/// `buf_len` 0 to size a buffer. The empty string (length 0) if no call on
/// this thread has failed. Successful calls leave the message as it was
/// (like `errno`): read it right after the failing call. Never fails.
///
/// # Safety
///
/// `buf` is NULL or points to `buf_len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hydroarm_last_error_message(buf: *mut c_char, buf_len: usize) -> usize {
    let r = catch_unwind(AssertUnwindSafe(|| {
        LAST.try_with(|last| {
            let Ok(last) = last.try_borrow() else { return 0 };
            let msg = &last.buf[..last.len];
            if !buf.is_null() && buf_len > 0 {
                let mut end = msg.len().min(buf_len - 1);
                // Cut on a character boundary: never before a continuation byte.
                while end > 0 && end < msg.len() && (msg[end] & 0xC0) == 0x80 {
                    end -= 1;
                }
                // SAFETY: buf has buf_len > end bytes (caller's contract).
                unsafe {
                    core::ptr::copy_nonoverlapping(msg.as_ptr(), buf.cast::<u8>(), end);
                    *buf.add(end) = 0;
                }
            }
            msg.len()
        })
        .unwrap_or(0)
    }));
    r.unwrap_or(0)
}

/// The code of the last call on this thread that failed; `HYDROARM_OK` if
/// none has. As `hydroarm_last_error_message`, successful calls leave it as
/// it was. Never fails.
#[unsafe(no_mangle)]
pub extern "C" fn hydroarm_last_error_status() -> HydroarmStatus {
    catch_unwind(|| LAST.try_with(|last| last.try_borrow().map(|l| l.status).unwrap_or(HYDROARM_OK)).unwrap_or(HYDROARM_OK)).unwrap_or(HYDROARM_OK)
}

/// The name of a status code, e.g. `"HYDROARM_DEAD_POINT"` (a static
/// string: never free it); `"HYDROARM_UNKNOWN_STATUS"` for a number that
/// is no code. Never fails.
#[unsafe(no_mangle)]
pub extern "C" fn hydroarm_status_name(status: c_int) -> *const c_char {
    let s: &'static core::ffi::CStr = match status {
        0 => c"HYDROARM_OK",
        1 => c"HYDROARM_NULL_POINTER",
        2 => c"HYDROARM_WRONG_LENGTH",
        3 => c"HYDROARM_BUFFER_TOO_SMALL",
        4 => c"HYDROARM_INVALID_ARGUMENT",
        5 => c"HYDROARM_INVALID_DESCRIPTION",
        6 => c"HYDROARM_FILE_ERROR",
        7 => c"HYDROARM_UNKNOWN_NAME",
        8 => c"HYDROARM_OUT_OF_ASSEMBLY",
        9 => c"HYDROARM_DEAD_POINT",
        10 => c"HYDROARM_UNREACHABLE",
        11 => c"HYDROARM_NUMERICAL",
        12 => c"HYDROARM_INVALID_OPTION",
        13 => c"HYDROARM_PANIC",
        14 => c"HYDROARM_OTHER_ERROR",
        _ => c"HYDROARM_UNKNOWN_STATUS",
    };
    s.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message() -> String {
        let mut buf = [0 as c_char; 256];
        let len = unsafe { hydroarm_last_error_message(buf.as_mut_ptr(), buf.len()) };
        let s = unsafe { core::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_owned();
        assert_eq!(len, s.len());
        s
    }

    #[test]
    fn a_panic_is_caught_and_reported() {
        let st = guard("hydroarm_test", || panic!("boom"));
        assert_eq!(st, HYDROARM_PANIC);
        assert_eq!(hydroarm_last_error_status(), HYDROARM_PANIC);
        assert_eq!(message(), "hydroarm_test: panicked (a bug of hydroarm; please report it): boom");
        let st = guard("hydroarm_test", || panic!("{}", String::from("formatted")));
        assert_eq!(st, HYDROARM_PANIC);
        assert!(message().ends_with(": formatted"));
    }

    #[test]
    fn success_keeps_the_last_error() {
        assert_eq!(guard("hydroarm_test", || Err(Fail::Null("hydroarm_test", "q"))), HYDROARM_NULL_POINTER);
        assert_eq!(guard("hydroarm_test", || Ok(())), HYDROARM_OK);
        assert_eq!(message(), "hydroarm_test: q is NULL");
        assert_eq!(hydroarm_last_error_status(), HYDROARM_NULL_POINTER);
    }

    #[test]
    fn a_long_message_is_cut_on_a_character_boundary() {
        let long = "μ".repeat(HYDROARM_MESSAGE_CAPACITY); // 2 bytes each
        let st = record(HYDROARM_OTHER_ERROR, format_args!("x{long}"));
        assert_eq!(st, HYDROARM_OTHER_ERROR);
        let len = unsafe { hydroarm_last_error_message(core::ptr::null_mut(), 0) };
        assert_eq!(len, 1 + 2 * ((HYDROARM_MESSAGE_CAPACITY - 1) / 2));
        // A small buffer cuts before the continuation byte too.
        let mut buf = [0 as c_char; 5];
        unsafe { hydroarm_last_error_message(buf.as_mut_ptr(), buf.len()) };
        let s = unsafe { core::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
        assert_eq!(s, "xμ");
    }

    #[test]
    fn every_code_has_its_name() {
        for (i, name) in [
            "HYDROARM_OK", "HYDROARM_NULL_POINTER", "HYDROARM_WRONG_LENGTH", "HYDROARM_BUFFER_TOO_SMALL",
            "HYDROARM_INVALID_ARGUMENT", "HYDROARM_INVALID_DESCRIPTION", "HYDROARM_FILE_ERROR", "HYDROARM_UNKNOWN_NAME",
            "HYDROARM_OUT_OF_ASSEMBLY", "HYDROARM_DEAD_POINT", "HYDROARM_UNREACHABLE", "HYDROARM_NUMERICAL",
            "HYDROARM_INVALID_OPTION", "HYDROARM_PANIC", "HYDROARM_OTHER_ERROR",
        ]
        .iter()
        .enumerate()
        {
            let got = unsafe { core::ffi::CStr::from_ptr(hydroarm_status_name(i as c_int)) };
            assert_eq!(got.to_str().unwrap(), *name);
            assert_eq!(format!("{:?}", status_of(i)), *name);
        }
        let got = unsafe { core::ffi::CStr::from_ptr(hydroarm_status_name(99)) };
        assert_eq!(got.to_str().unwrap(), "HYDROARM_UNKNOWN_STATUS");
    }

    fn status_of(i: usize) -> HydroarmStatus {
        [
            HYDROARM_OK, HYDROARM_NULL_POINTER, HYDROARM_WRONG_LENGTH, HYDROARM_BUFFER_TOO_SMALL, HYDROARM_INVALID_ARGUMENT,
            HYDROARM_INVALID_DESCRIPTION, HYDROARM_FILE_ERROR, HYDROARM_UNKNOWN_NAME, HYDROARM_OUT_OF_ASSEMBLY, HYDROARM_DEAD_POINT,
            HYDROARM_UNREACHABLE, HYDROARM_NUMERICAL, HYDROARM_INVALID_OPTION, HYDROARM_PANIC, HYDROARM_OTHER_ERROR,
        ][i]
    }
}
