//! Labels out: the segment count, vertex or face labels, one segment as a mesh, and the cut
//! curves between segments.

use crate::call::*;
use crate::handle::*;
use crate::status::*;
use gcfseg_core::error::Error;
use gcfseg_core::segmentation::export::{segment_boundaries, segment_mesh};

/// Which elements `gcfseg_get_labels` returns labels for.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_element {
    GCFSEG_VERTEX = 1,
    GCFSEG_FACE = 2,
}

/// Number of segments of the last segmentation; labels run from 0 to count - 1.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_segment_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let out = unsafe { out_ref(out, "out") }?;
        *out = state.session.segmentation()?.0.count;
        Ok(())
    })
}

/// Copies the labels of every vertex (`GCFSEG_VERTEX`, `len` >= n_vertices) or face
/// (`GCFSEG_FACE`, `len` >= n_faces) into `out`. Unreferenced vertices get `GCFSEG_NO_LABEL`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_labels(
    mesh: *const gcfseg_mesh,
    element: u32,
    out: *mut u32,
    len: usize,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let seg = state.session.segmentation()?.0;
        let labels = match element {
            1 => &seg.vertex_labels,
            2 => &seg.face_labels,
            e => {
                return Err(Error::invalid_argument(format!(
                    "element = {e}: use GCFSEG_VERTEX (1) or GCFSEG_FACE (2)"
                )));
            }
        };
        unsafe { output_slice(out, len, labels.len(), "labels") }?.copy_from_slice(labels);
        Ok(())
    })
}

/// One segment of the last segmentation as a mesh of its own (`gcfseg_get_segment_mesh`): the
/// faces labelled `segment` in increasing face order, and the vertices they reference in
/// increasing vertex order (a vertex on a cut is in every segment with a face around it), so
/// `triangles` are the caller's triangles re-indexed. The counts are filled on every call; an
/// array is filled where its pointer is non-NULL, and then needs its capacity: call once with
/// NULL arrays to learn the sizes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_segment_mesh {
    /// Set by the caller to sizeof(gcfseg_segment_mesh).
    pub struct_size: usize,
    /// Out: vertices and faces of the segment.
    pub n_vertices: usize,
    pub n_faces: usize,
    /// In: capacity of `vertices`.
    pub vertex_capacity: usize,
    /// Out: the caller's vertex id of each local vertex.
    pub vertices: *mut u32,
    /// In: capacity of `faces`, in faces (`triangles` holds 3 × face_capacity indices).
    pub face_capacity: usize,
    /// Out: the caller's face id of each local triangle.
    pub faces: *mut u32,
    /// Out: 3 local vertex indices (into `vertices`) per face.
    pub triangles: *mut u32,
}

/// Every cut curve of the last segmentation (`gcfseg_get_boundaries`): chains of mesh edges
/// between faces of two different labels a < b (mesh border edges are not cuts; an edge of a
/// non-manifold fan with several labels is on the curve of every pair). A curve stops where
/// three or more segments meet and where it reaches the mesh border (open); otherwise it is
/// a loop (closed: its last vertex joins its first, no vertex repeated). Its first edge runs
/// the way the winding of its face in segment a does (segment a on the left of the curve on
/// an outward-oriented mesh). Curves come in order of (a, b), open before closed, then first
/// vertex; a loop starts at its smallest vertex. Counts are filled on every call; an array is
/// filled where its pointer is non-NULL and then needs its capacity: call once with NULL
/// arrays to learn the sizes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_boundaries {
    /// Set by the caller to sizeof(gcfseg_boundaries).
    pub struct_size: usize,
    /// Out: number of curves, and of points over all curves.
    pub n_curves: usize,
    pub n_points: usize,
    /// In: capacity of the per-curve arrays, in curves.
    pub curve_capacity: usize,
    /// Out: the two labels of each curve (2 per curve, the smaller first).
    pub labels: *mut u32,
    /// Out: 1 for a closed curve, 0 for an open one.
    pub closed: *mut u32,
    /// Out: number of points of each curve; curve i's points follow those of curves < i.
    pub point_counts: *mut usize,
    /// In: capacity of `points`.
    pub point_capacity: usize,
    /// Out: the vertex ids of all curves, one after the other.
    pub points: *mut u32,
}

/// Fills `*out` with segment `segment` of the last segmentation (Fiedler or GCF) as a mesh:
/// see `gcfseg_segment_mesh`. `segment` must be below `gcfseg_segment_count`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_segment_mesh(
    mesh: *const gcfseg_mesh,
    segment: u32,
    out: *mut gcfseg_segment_mesh,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        if out.is_null() {
            return Err(null("out"));
        }
        let seg = state.session.segmentation()?.0;
        if segment as usize >= seg.count {
            return Err(Error::invalid_argument(format!(
                "segment {segment} does not exist: the last segmentation has {} segments",
                seg.count
            )));
        }
        let empty = gcfseg_segment_mesh {
            struct_size: std::mem::size_of::<gcfseg_segment_mesh>(),
            n_vertices: 0,
            n_faces: 0,
            vertex_capacity: 0,
            vertices: std::ptr::null_mut(),
            face_capacity: 0,
            faces: std::ptr::null_mut(),
            triangles: std::ptr::null_mut(),
        };
        let mut p = unsafe { read_versioned(out, empty, "gcfseg_segment_mesh", true) }?;
        let part = segment_mesh(state.session.mesh(), &seg.face_labels, segment)?;
        p.n_vertices = part.vertices.len();
        p.n_faces = part.faces.len();
        unsafe { write_versioned(out, p, "gcfseg_segment_mesh") }?;
        if !p.vertices.is_null() {
            check_capacity(
                p.n_vertices,
                p.vertex_capacity,
                "segment_mesh.vertex_capacity",
            )?;
        }
        if !(p.faces.is_null() && p.triangles.is_null()) {
            check_capacity(p.n_faces, p.face_capacity, "segment_mesh.face_capacity")?;
        }
        unsafe {
            if !p.vertices.is_null() {
                std::slice::from_raw_parts_mut(p.vertices, p.n_vertices)
                    .copy_from_slice(&part.vertices);
            }
            if !p.faces.is_null() {
                std::slice::from_raw_parts_mut(p.faces, p.n_faces).copy_from_slice(&part.faces);
            }
            if !p.triangles.is_null() {
                std::slice::from_raw_parts_mut(p.triangles, 3 * p.n_faces)
                    .copy_from_slice(part.triangles.as_flattened());
            }
        }
        Ok(())
    })
}

/// Fills `*out` with the cut curves of the last segmentation (Fiedler or GCF): see
/// `gcfseg_boundaries`. One segment gives no curve.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_boundaries(
    mesh: *const gcfseg_mesh,
    out: *mut gcfseg_boundaries,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        if out.is_null() {
            return Err(null("out"));
        }
        let seg = state.session.segmentation()?.0;
        let empty = gcfseg_boundaries {
            struct_size: std::mem::size_of::<gcfseg_boundaries>(),
            n_curves: 0,
            n_points: 0,
            curve_capacity: 0,
            labels: std::ptr::null_mut(),
            closed: std::ptr::null_mut(),
            point_counts: std::ptr::null_mut(),
            point_capacity: 0,
            points: std::ptr::null_mut(),
        };
        let mut p = unsafe { read_versioned(out, empty, "gcfseg_boundaries", true) }?;
        let curves = segment_boundaries(state.session.mesh(), &seg.face_labels)?;
        p.n_curves = curves.len();
        p.n_points = curves.iter().map(|c| c.vertices.len()).sum();
        unsafe { write_versioned(out, p, "gcfseg_boundaries") }?;
        if !(p.labels.is_null() && p.closed.is_null() && p.point_counts.is_null()) {
            check_capacity(p.n_curves, p.curve_capacity, "boundaries.curve_capacity")?;
        }
        if !p.points.is_null() {
            check_capacity(p.n_points, p.point_capacity, "boundaries.point_capacity")?;
        }
        unsafe {
            let mut at = 0;
            for (i, c) in curves.iter().enumerate() {
                if !p.labels.is_null() {
                    *p.labels.add(2 * i) = c.labels[0];
                    *p.labels.add(2 * i + 1) = c.labels[1];
                }
                if !p.closed.is_null() {
                    *p.closed.add(i) = u32::from(c.closed);
                }
                if !p.point_counts.is_null() {
                    *p.point_counts.add(i) = c.vertices.len();
                }
                if !p.points.is_null() {
                    std::slice::from_raw_parts_mut(p.points.add(at), c.vertices.len())
                        .copy_from_slice(&c.vertices);
                }
                at += c.vertices.len();
            }
        }
        Ok(())
    })
}
