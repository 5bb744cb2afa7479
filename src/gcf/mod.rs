//! The GCF method (`gcf-mesh-segmentation.md`): the geodesic curvature flow of one distance
//! field (eq. 3.9, [`curvature_flow`]) and of groups of neighbouring sources
//! ([`grouped_flow`]), the metric R over all sources or landmarks ([`metric`]), the spectral
//! embedding of its Gaussian affinity (eq. 3.12, [`spectral_embedding`]), the automatic
//! segment count ([`automatic_k`]) and the segmentation by k-means ([`segmentation`]).

pub mod automatic_k;
pub mod curvature_flow;
pub mod grouped_flow;
pub mod metric;
pub mod segmentation;
pub mod spectral_embedding;
