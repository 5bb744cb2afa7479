//! The C libraries: `libgcfseg.so` and `libgcfseg.a`, holding every `extern "C"` function of
//! the `gcfseg_capi` crate (capi/src), whose re-export links them in.

pub use gcfseg_capi::*;
