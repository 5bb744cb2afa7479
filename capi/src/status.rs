//! Status codes, the thread-local error message, the panic boundary every exported function
//! runs in, and the warnings of a segmentation that did its best instead of failing.

use crate::call::out_ref;
use crate::handle::{gcfseg_mesh, lock, on_handle};
use gcfseg_core::error::{Error, ErrorKind, Result};
use std::cell::RefCell;
use std::ffi::{c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Result of every fallible function. `GCFSEG_OK` is 0; the others name one kind of failure,
/// and `gcfseg_last_error_message` says which element or argument caused it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_status {
    GCFSEG_OK = 0,
    /// A required pointer argument was NULL.
    GCFSEG_NULL_POINTER = 1,
    /// The mesh arrays are unusable: empty, non-finite coordinate, index out of range.
    GCFSEG_INVALID_MESH = 2,
    /// A parameter is out of its documented range.
    GCFSEG_INVALID_ARGUMENT = 3,
    /// Results were asked for before they were computed.
    GCFSEG_NOT_READY = 4,
    /// An output buffer is shorter than the result; the message gives the needed length.
    GCFSEG_BUFFER_TOO_SMALL = 5,
    /// The computation would need more memory than the handle's limit (or than is available).
    GCFSEG_TOO_LARGE = 6,
    /// A solver failed to converge or met a non-positive-definite matrix.
    GCFSEG_NUMERICAL_FAILURE = 7,
    /// The progress callback returned false; the handle stays usable.
    GCFSEG_CANCELLED = 8,
    /// Another call on the same handle is running: from another thread, or the call whose
    /// progress callback is making this one.
    GCFSEG_BUSY = 9,
    /// A bug in gcfseg (a caught panic); please report it with the message.
    GCFSEG_INTERNAL_ERROR = 10,
}
use gcfseg_status::*;

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

pub(crate) fn set_last_error(message: &str) {
    LAST_ERROR.with(|e| {
        let mut e = e.borrow_mut();
        e.clear();
        e.push_str(message);
    });
}

pub(crate) fn status_of(kind: ErrorKind) -> gcfseg_status {
    match kind {
        ErrorKind::NullPointer => GCFSEG_NULL_POINTER,
        ErrorKind::InvalidMesh => GCFSEG_INVALID_MESH,
        ErrorKind::InvalidArgument => GCFSEG_INVALID_ARGUMENT,
        ErrorKind::NotReady => GCFSEG_NOT_READY,
        ErrorKind::BufferTooSmall => GCFSEG_BUFFER_TOO_SMALL,
        ErrorKind::TooLarge => GCFSEG_TOO_LARGE,
        ErrorKind::NumericalFailure => GCFSEG_NUMERICAL_FAILURE,
        ErrorKind::Cancelled => GCFSEG_CANCELLED,
        ErrorKind::Busy => GCFSEG_BUSY,
        ErrorKind::Internal => GCFSEG_INTERNAL_ERROR,
    }
}

pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The panic boundary around every exported function: a panic becomes
/// `GCFSEG_INTERNAL_ERROR`, an error its status; the message goes to the thread-local slot.
pub(crate) fn boundary(work: impl FnOnce() -> Result<()>) -> gcfseg_status {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(Ok(())) => {
            set_last_error("");
            GCFSEG_OK
        }
        Ok(Err(e)) => {
            set_last_error(&e.message);
            status_of(e.kind)
        }
        Err(payload) => {
            set_last_error(&format!(
                "internal error (a bug in gcfseg): {}",
                panic_message(&*payload)
            ));
            GCFSEG_INTERNAL_ERROR
        }
    }
}

/// A static English name for a status code ("unknown status" for values not in the enum).
#[unsafe(no_mangle)]
pub extern "C" fn gcfseg_status_str(status: c_int) -> *const c_char {
    let s: &'static str = match status {
        0 => "ok\0",
        1 => "null pointer\0",
        2 => "invalid mesh\0",
        3 => "invalid argument\0",
        4 => "not ready: results asked for before they were computed\0",
        5 => "buffer too small\0",
        6 => "too large for the memory limit\0",
        7 => "numerical failure\0",
        8 => "cancelled\0",
        9 => "busy: another call is running on this handle\0",
        10 => "internal error\0",
        _ => "unknown status\0",
    };
    s.as_ptr() as *const c_char
}

/// Copies the message of the last failed call on this thread (empty after a success) into
/// `buf` (NUL-terminated, truncated to `len - 1` bytes; `buf` may be NULL when `len` is 0).
/// Returns the message's full length in bytes, without the NUL, like snprintf.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_last_error_message(buf: *mut c_char, len: usize) -> usize {
    catch_unwind(|| {
        LAST_ERROR.with(|e| {
            let e = e.borrow();
            if !buf.is_null() && len > 0 {
                let n = e.len().min(len - 1);
                unsafe {
                    std::ptr::copy_nonoverlapping(e.as_ptr(), buf as *mut u8, n);
                    *buf.add(n) = 0;
                }
            }
            e.len()
        })
    })
    .unwrap_or(0)
}

/// The number of warnings of the last segmentation call on this handle into `*out`: 0 when
/// the method did as asked, and after a failed call (the warnings are cleared when a
/// segmentation call starts). The segmentation calls (`gcfseg_fiedler_segment`,
/// `gcfseg_fiedler_refine`, `gcfseg_gcf_segment` and their `_homogenised` forms) follow one
/// rule when asked for more than the mesh allows: they do the best possible and return
/// `GCFSEG_OK` with a warning. A k larger than the vertex count, than the separated maxima of
/// every component's Fiedler profile, or than the distinct points of a GCF embedding (fewer
/// dimensions than k) gives each component the most segments it allows, and the warning
/// "k = <k> is more than the mesh allows: <why>, so at most k = <r>; segmented with k = <r>"
/// (for `gcfseg_fiedler_refine` prefixed by "refining segment <s>: "). Parameters invalid
/// whatever the mesh (a window outside (0, 1), a NaN or negative value, an unknown enum value,
/// thresholds that leave a band empty) still fail with `GCFSEG_INVALID_ARGUMENT`. Other calls
/// leave the warnings as they are.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_warning_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let out = unsafe { out_ref(out, "out") }?;
        *out = state.warnings.len();
        Ok(())
    })
}

/// Copies warning `index` (0 ≤ index < `gcfseg_warning_count`) of the last segmentation call
/// into `buf`, as `gcfseg_last_error_message` does: NUL-terminated, truncated to `len - 1`
/// bytes of UTF-8 (`buf` may be NULL when `len` is 0, to ask for the length). Returns the
/// warning's full length in bytes, without the NUL; a warning is never empty, so 0 means
/// there is none: `index` out of range, `mesh` NULL or busy (`buf` then gets "" when `len` >
/// 0, and `gcfseg_last_error_message` says which).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_warning(
    mesh: *const gcfseg_mesh,
    index: usize,
    buf: *mut c_char,
    len: usize,
) -> usize {
    let mut needed = 0usize;
    let _ = boundary(|| {
        if !buf.is_null() && len > 0 {
            unsafe { *buf = 0 };
        }
        let state = lock(mesh)?;
        let w = state.warnings.get(index).ok_or_else(|| {
            Error::invalid_argument(format!(
                "warning {index} does not exist: the last segmentation call left {}",
                state.warnings.len()
            ))
        })?;
        if !buf.is_null() && len > 0 {
            let n = w.len().min(len - 1);
            unsafe {
                std::ptr::copy_nonoverlapping(w.as_ptr(), buf as *mut u8, n);
                *buf.add(n) = 0;
            }
        }
        needed = w.len();
        Ok(())
    });
    needed
}
