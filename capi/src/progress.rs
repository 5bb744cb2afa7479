//! The progress callback: the handle's hook, called with a fraction and a stage name;
//! returning false cancels the computation.

use crate::handle::*;
use crate::status::*;
use gcfseg_core::error::Result;
use gcfseg_core::progress::Progress;
use std::ffi::{CString, c_char, c_void};

/// Called during long work with the fraction done (0..1) and the stage's name. Return true
/// to continue, false to cancel: the running call then returns `GCFSEG_CANCELLED` after at
/// most one more linear solve. It is called on the thread that made the call, and must not
/// throw or unwind.
pub type gcfseg_progress_fn = Option<
    unsafe extern "C" fn(user_data: *mut c_void, fraction: f32, stage: *const c_char) -> bool,
>;

pub(crate) struct ProgressHook {
    pub(crate) callback: gcfseg_progress_fn,
    pub(crate) user_data: *mut c_void,
}

/// Sets (or, with NULL, removes) the progress callback used by later calls on this handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_set_progress(
    mesh: *mut gcfseg_mesh,
    callback: gcfseg_progress_fn,
    user_data: *mut c_void,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        state.progress = ProgressHook {
            callback,
            user_data,
        };
        Ok(())
    })
}

/// Runs `work` with the handle's progress callback wired in.
pub(crate) fn with_progress<T>(
    hook: &ProgressHook,
    work: impl FnOnce(&mut Progress) -> Result<T>,
) -> Result<T> {
    match hook.callback {
        None => work(&mut Progress::none()),
        Some(cb) => {
            let user_data = hook.user_data;
            let mut call = |fraction: f32, stage: &str| {
                let stage = CString::new(stage).unwrap_or_default();
                unsafe { cb(user_data, fraction, stage.as_ptr()) }
            };
            work(&mut Progress::new(&mut call))
        }
    }
}
