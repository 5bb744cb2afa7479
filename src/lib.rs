//! gcfseg: segmentation of triangle meshes into meaningful parts by spectral methods.
//!
//! One folder per stage of the pipeline:
//! - [`geometry`]: the mesh (validation, topology), Laplacians, surface operators, initial
//!   distances, isotropic remeshing;
//! - [`numerics`]: sparse Cholesky, conjugate gradients, eigenpairs;
//! - [`fiedler`]: the Fiedler method (sorted Fiedler vector, profile, cuts, refinement);
//! - [`gcf`]: the GCF method (curvature flow, metric R, spectral embedding, automatic k,
//!   k-means segmentation);
//! - [`segmentation`]: the [`Segmentation`] both methods produce and the stages they share
//!   (k-means, labels, per-segment export, homogenised segmentation);
//! - [`eval`]: the Princeton benchmark's quality measures and generated ground-truth shapes;
//! - [`session`]: a mesh with the results computed on it and the rule for reusing them, as
//!   the C API's handle and the CLI keep it.
//!
//! This crate is pure Rust; the C API is the `gcfseg-capi` crate (`capi/`).

// Index loops walk several arrays in step (and `!(x > 0.0)` deliberately treats NaN as "not
// positive"): both are house style, not mistakes.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod eval;
pub mod fiedler;
pub mod gcf;
pub mod geometry;
pub mod numerics;
pub mod progress;
pub mod segmentation;
pub mod session;

pub use error::{Error, ErrorKind, Result};
pub use fiedler::segmentation::{FiedlerParams, SpectrumCache, fiedler_segment, refine_segment};
pub use gcf::segmentation::GcfParams;
pub use geometry::laplacian::Weights;
pub use geometry::mesh::{Mesh, MeshInfo, NO_LABEL};
pub use progress::Progress;
pub use segmentation::Segmentation;
pub use session::Session;
