//! gcfseg: segmentation of triangle meshes into meaningful parts by spectral methods.
//!
//! The pipeline, one module per stage: [`mesh`] (validation, topology), [`laplacian`]
//! (unit and cotangent operators), [`eigen`] (Fiedler pairs), [`fiedler_profile`] (sorted
//! vector, second differences, cuts), [`labels`] (vertex/face labels, connected pieces) and
//! [`fiedler_segmentation`] (the whole method per component, and divide-and-conquer
//! refinement). The GCF method: [`surface_operators`] (DEC gradient and divergence, eqs.
//! 3.10–3.11), [`geodesic_distance`] (initial metrics), [`curvature_flow`] (eq. 3.9),
//! [`gcf_metric`] (R over all sources or landmarks), [`spectral_embedding`] (eq. 3.12, N,
//! Y = Λ^½ E), [`kmeans`] and [`gcf_segmentation`]; [`sparse_cholesky`] is their factorisation.
//! [`isotropic_remeshing`] homogenises a mesh and [`homogenised_segmentation`] segments
//! that and carries the labels back; [`segment_export`] turns labels into per-segment meshes and cut curves.
//! [`segmentation_quality`] measures labelings against a reference, and [`ground_truth_shapes`]
//! generates shapes whose parts are known.
//! [`ffi`] is the C boundary and nothing else.

mod conjugate_gradients;
pub mod curvature_flow;
pub mod eigen;
pub mod error;
pub mod ffi;
pub mod fiedler_profile;
pub mod fiedler_segmentation;
pub mod gcf_metric;
pub mod gcf_segmentation;
pub mod geodesic_distance;
pub mod ground_truth_shapes;
pub mod grouped_curvature_flow;
pub mod homogenised_segmentation;
pub mod isotropic_remeshing;
pub mod kmeans;
pub mod labels;
pub mod laplacian;
pub mod mesh;
pub mod progress;
pub mod segment_export;
pub mod segmentation_quality;
pub mod sparse_cholesky;
pub mod spectral_embedding;
pub mod surface_operators;

pub use error::{Error, ErrorKind, Result};
pub use fiedler_segmentation::{
    FiedlerParams, Segmentation, SpectrumCache, fiedler_segment, refine_segment,
};
pub use laplacian::Weights;
pub use mesh::{Mesh, MeshInfo, NO_LABEL};
pub use progress::Progress;
