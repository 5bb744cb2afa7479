//! The core's error type: one kind per failure the C API reports, plus a message that names the
//! offending element. The C boundary maps `ErrorKind` one-to-one onto `gcfseg_status`.

use std::fmt;

/// What went wrong, independent of the message. Each kind has its own C status code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    NullPointer,
    InvalidMesh,
    InvalidArgument,
    NotReady,
    BufferTooSmall,
    TooLarge,
    NumericalFailure,
    Cancelled,
    Busy,
    Internal,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    pub kind: ErrorKind,
    pub message: String,
}

impl Error {
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error {
            kind,
            message: message.into(),
        }
    }
    pub fn invalid_mesh(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidMesh, message)
    }
    pub fn invalid_argument(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidArgument, message)
    }
    pub fn too_large(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::TooLarge, message)
    }
    pub fn numerical(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::NumericalFailure, message)
    }
    pub fn cancelled(stage: &str) -> Self {
        Self::new(
            ErrorKind::Cancelled,
            format!("cancelled by the progress callback during '{stage}'"),
        )
    }
    pub fn not_ready(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::NotReady, message)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;

/// Allocates a zero-filled vector without aborting the process when memory runs out:
/// `Vec::with_capacity` would call `handle_alloc_error`, which aborts the host (MeshLab).
pub fn try_vec<T: Clone>(len: usize, value: T, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        Error::too_large(format!(
            "cannot allocate {what}: {len} elements of {} bytes",
            std::mem::size_of::<T>()
        ))
    })?;
    v.resize(len, value);
    Ok(v)
}
