//! The Princeton Segmentation Benchmark's measures between two labelings of one mesh.

use crate::call::*;
use crate::handle::*;
use crate::status::*;
use gcfseg_core::error::Error;

/// The four measures of the Princeton Segmentation Benchmark (Chen, Golovinskiy, Funkhouser
/// 2009) between two face labelings of one mesh, as `gcfseg_compare_segmentations` reports
/// them: `a` is the segmentation under test, `b` the reference. All are 0 for identical
/// labelings (and for labelings that differ only in their label values).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_quality {
    /// Set by the caller to sizeof(gcfseg_quality); only that many bytes are written.
    pub struct_size: usize,
    /// 1 - Rand Index over unordered face pairs, counted by faces (the benchmark), in [0, 1].
    pub rand_index_error: f64,
    /// Hamming distance (missing_rate + false_alarm_rate) / 2, weighted by face area.
    pub hamming_distance: f64,
    /// Rm: area of each segment of b outside its best-overlapping segment of a, summed, over
    /// the total area (over-segmenting a raises it).
    pub missing_rate: f64,
    /// Rf: the same with a and b swapped (under-segmenting a raises it).
    pub false_alarm_rate: f64,
    /// Global and Local Consistency Error, counted by faces; 0 when one labeling refines the
    /// other.
    pub gce: f64,
    pub lce: f64,
    /// Mean graph-geodesic distance (Dijkstra along edges) from the cut vertices of each
    /// labeling to the nearest cut vertex of the other, both sides pooled, over
    /// `average_radius`. 0 when neither has a cut; +infinity when a cut vertex reaches no cut
    /// of the other labeling (it has none, or none in that connected component).
    pub cut_discrepancy: f64,
    /// Area-weighted mean distance of the surface (face centroids) to its area centroid.
    pub average_radius: f64,
    /// Distinct labels of a and of b.
    pub n_segments_a: usize,
    pub n_segments_b: usize,
    /// Vertices on the cuts of a and of b (endpoints of edges between differently labelled
    /// faces).
    pub n_cut_vertices_a: usize,
    pub n_cut_vertices_b: usize,
}

/// Compares two per-face labelings of `mesh` (`n_faces` labels each, any uint32 values; only
/// equality matters) with the Princeton benchmark's measures, into `*out` (whose
/// `struct_size` the caller sets). `labels_a` is the segmentation under test, `labels_b` the
/// reference (ground truth): only the missing and false-alarm rates depend on which is which.
/// Needs no segmentation on the handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_compare_segmentations(
    mesh: *const gcfseg_mesh,
    labels_a: *const u32,
    labels_b: *const u32,
    n_faces: usize,
    out: *mut gcfseg_quality,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let size = unsafe { *(out as *const usize) };
        if size < std::mem::size_of::<usize>() {
            return Err(Error::invalid_argument(format!(
                "out.struct_size is {size}: set it to sizeof(gcfseg_quality)"
            )));
        }
        let state = lock(mesh)?;
        let n = state.session.mesh().triangles.len();
        if n_faces != n {
            return Err(Error::invalid_argument(format!(
                "n_faces = {n_faces} but the mesh has {n} faces: give one label per face"
            )));
        }
        let a = unsafe { input_slice(labels_a, n_faces, "labels_a") }?;
        let b = unsafe { input_slice(labels_b, n_faces, "labels_b") }?;
        let q = gcfseg_core::eval::quality::compare(state.session.mesh(), a, b)?;
        let value = gcfseg_quality {
            struct_size: std::mem::size_of::<gcfseg_quality>(),
            rand_index_error: q.rand_index_error,
            hamming_distance: q.hamming_distance,
            missing_rate: q.missing_rate,
            false_alarm_rate: q.false_alarm_rate,
            gce: q.gce,
            lce: q.lce,
            cut_discrepancy: q.cut_discrepancy,
            average_radius: q.average_radius,
            n_segments_a: q.n_segments_a,
            n_segments_b: q.n_segments_b,
            n_cut_vertices_a: q.n_cut_vertices_a,
            n_cut_vertices_b: q.n_cut_vertices_b,
        };
        unsafe { write_versioned(out, value, "gcfseg_quality") }
    })
}
