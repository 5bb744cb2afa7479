//! Judging segmentations: the Princeton Segmentation Benchmark's measures against a
//! reference ([`quality`]) and generated shapes whose parts are known
//! ([`ground_truth_shapes`], [`surfaces_of_revolution`]).

pub mod ground_truth_shapes;
pub mod quality;
pub mod surfaces_of_revolution;
