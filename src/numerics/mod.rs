//! The linear algebra under both methods: the sparse Cholesky factorisation with a shared
//! symbolic analysis ([`sparse_cholesky`]), preconditioned conjugate gradients
//! ([`conjugate_gradients`]) and the smallest eigenpairs of a mesh Laplacian ([`eigen`]).

pub mod conjugate_gradients;
pub mod eigen;
pub mod sparse_cholesky;
