//! What both methods produce, and the stages they share: the [`Segmentation`] type,
//! [`kmeans`], vertex and face [`labels`], cuts moved onto concave creases
//! ([`boundary_refinement`]), per-segment meshes and cut curves ([`export`]),
//! and the segmentation of a homogenised (remeshed) mesh carried back to the input
//! ([`homogenised`]).

pub mod boundary_refinement;
pub mod concave_merge;
pub mod export;
pub mod homogenised;
pub mod kmeans;
pub mod labels;

/// A segmentation of a mesh: labels per vertex and face and the evidence behind them.
#[derive(Clone, Debug)]
pub struct Segmentation {
    pub vertex_labels: Vec<u32>,
    pub face_labels: Vec<u32>,
    pub count: usize,
    pub components: Vec<crate::fiedler::spectrum::ComponentRun>,
    /// Fiedler value per vertex of the mesh (NaN for vertices the computation did not cover:
    /// unreferenced ones, or those outside the refined segment).
    pub fiedler: Vec<f64>,
    /// A GCF segmentation's evidence for its k, per component (empty for a Fiedler one).
    pub gcf_components: Vec<crate::gcf::automatic_k::GcfComponentSpectrum>,
    /// With k = 0, the boundaries of the over-segmentation and what the automatic count's merge
    /// did with each (`concave_merge::merge_plan`), in the over-segmentation's labels; empty
    /// when k was given.
    pub merged_boundaries: Vec<concave_merge::BoundaryStrength>,
    /// What the method could not do as asked and did instead (a k clamped to what the mesh
    /// allows, a fallback path taken), in words a person can read. Empty when it did as asked.
    pub warnings: Vec<String>,
}
