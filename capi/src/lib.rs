//! The C boundary, and the only place that touches raw pointers: it checks and converts the
//! caller's arguments, calls the core, and turns every outcome — including a panic — into a
//! `gcfseg_status` plus a thread-local message. Nothing here computes.
#![allow(non_camel_case_types)]
#![allow(clippy::missing_safety_doc)]

mod call;
pub mod fiedler;
pub mod gcf;
pub mod handle;
pub mod labels;
pub mod progress;
pub mod quality;
pub mod remesh;
pub mod status;

pub use fiedler::*;
pub use gcf::*;
pub use handle::*;
pub use labels::*;
pub use progress::*;
pub use quality::*;
pub use remesh::*;
pub use status::*;

use std::ffi::c_char;

/// Major version of the library (semantic versioning), equal to Cargo.toml's.
pub const GCFSEG_VERSION_MAJOR: u32 = 0;
/// Minor version of the library.
pub const GCFSEG_VERSION_MINOR: u32 = 1;
/// Patch version of the library.
pub const GCFSEG_VERSION_PATCH: u32 = 0;
/// Version of the binary interface. The rules: adding a function, an enum value or a field at
/// the end of a struct that starts with `struct_size` keeps it (old callers pass their smaller
/// `struct_size` and get the defaults for the rest); removing or renaming a function, changing
/// a parameter, a return type, an existing field or an enum value's number bumps it. Compare
/// `gcfseg_abi_version()` with this macro at start-up: a library of another ABI version must
/// not be used.
pub const GCFSEG_ABI_VERSION: u32 = 1;
/// Label of vertices that belong to no segment (unreferenced vertices).
pub const GCFSEG_NO_LABEL: u32 = u32::MAX;
/// Memory limit of a new handle: 4 GiB.
pub const GCFSEG_DEFAULT_MEMORY_LIMIT: u64 = 4_294_967_296;

const fn parse_u32(s: &str) -> u32 {
    let b = s.as_bytes();
    let mut i = 0;
    let mut v = 0u32;
    while i < b.len() {
        v = v * 10 + (b[i] - b'0') as u32;
        i += 1;
    }
    v
}
const _: () = assert!(GCFSEG_VERSION_MAJOR == parse_u32(env!("CARGO_PKG_VERSION_MAJOR")));
const _: () = assert!(GCFSEG_VERSION_MINOR == parse_u32(env!("CARGO_PKG_VERSION_MINOR")));
const _: () = assert!(GCFSEG_VERSION_PATCH == parse_u32(env!("CARGO_PKG_VERSION_PATCH")));

/// The library's version, "MAJOR.MINOR.PATCH", a static string.
#[unsafe(no_mangle)]
pub extern "C" fn gcfseg_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr() as *const c_char
}

/// The ABI version the library was built with; equal to `GCFSEG_ABI_VERSION` when the header
/// and the library match.
#[unsafe(no_mangle)]
pub extern "C" fn gcfseg_abi_version() -> u32 {
    GCFSEG_ABI_VERSION
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::status::gcfseg_status::*;
    use gcfseg_core::error::ErrorKind;
    use std::panic::AssertUnwindSafe;

    fn last_message() -> String {
        let needed = unsafe { gcfseg_last_error_message(std::ptr::null_mut(), 0) };
        let mut buf = vec![0 as c_char; needed + 1];
        unsafe { gcfseg_last_error_message(buf.as_mut_ptr(), buf.len()) };
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn a_panic_becomes_internal_error_with_its_message() {
        let status = boundary(|| panic!("boom at triangle 3"));
        assert_eq!(status, GCFSEG_INTERNAL_ERROR);
        assert_eq!(
            last_message(),
            "internal error (a bug in gcfseg): boom at triangle 3"
        );
        assert_eq!(boundary(|| Ok(())), GCFSEG_OK);
        assert_eq!(last_message(), "");
    }

    #[test]
    fn a_handle_whose_call_panicked_stays_usable() {
        let pos = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let tri = [0u32, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let mut mesh = std::ptr::null_mut();
        assert_eq!(
            unsafe { gcfseg_mesh_new(pos.as_ptr(), 4, tri.as_ptr(), 4, &mut mesh) },
            GCFSEG_OK
        );
        // Poison the handle's lock the way a panic inside a call would.
        let handle = unsafe { &*mesh };
        let _ = std::panic::catch_unwind(AssertUnwindSafe(|| {
            let _guard = handle.state.lock().unwrap();
            panic!("inside a call");
        }));
        assert!(handle.state.is_poisoned());
        let mut params = default_fiedler_params();
        params.k = 1;
        assert_eq!(unsafe { gcfseg_fiedler_segment(mesh, &params) }, GCFSEG_OK);
        let mut count = 0usize;
        assert_eq!(unsafe { gcfseg_segment_count(mesh, &mut count) }, GCFSEG_OK);
        assert!(count >= 1);
        unsafe { gcfseg_mesh_free(mesh) };
    }

    #[test]
    fn every_error_kind_has_its_own_status() {
        use std::collections::BTreeSet;
        let kinds = [
            ErrorKind::NullPointer,
            ErrorKind::InvalidMesh,
            ErrorKind::InvalidArgument,
            ErrorKind::NotReady,
            ErrorKind::BufferTooSmall,
            ErrorKind::TooLarge,
            ErrorKind::NumericalFailure,
            ErrorKind::Cancelled,
            ErrorKind::Busy,
            ErrorKind::Internal,
        ];
        let codes: BTreeSet<i32> = kinds.iter().map(|&k| status_of(k) as i32).collect();
        assert_eq!(codes, (1..=10).collect());
        for c in 0..=10 {
            let s = unsafe { std::ffi::CStr::from_ptr(gcfseg_status_str(c)) };
            assert_ne!(s.to_str().unwrap(), "unknown status");
        }
    }
}
