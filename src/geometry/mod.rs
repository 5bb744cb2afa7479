//! The mesh and what is computed on its surface: validation and topology ([`mesh`]), graph
//! and cotangent Laplacians ([`laplacian`]), discrete gradient, divergence and curvature
//! ([`surface_operators`]), initial distances ([`geodesic_distance`]) and the isotropic
//! remesher with its closest-point locator ([`isotropic_remeshing`]).

pub mod geodesic_distance;
pub mod isotropic_remeshing;
pub mod laplacian;
pub mod mesh;
pub mod surface_operators;
