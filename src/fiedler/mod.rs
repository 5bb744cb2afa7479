//! The Fiedler method (`fiedler-spectral-segmentation.md`): per connected component the
//! spectrum ([`spectrum`]), the sorted Fiedler vector's profile and its cuts ([`profile`]),
//! and the whole method with its divide-and-conquer refinement ([`segmentation`]).

pub mod profile;
pub mod segmentation;
pub mod spectrum;
