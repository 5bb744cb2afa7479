//! Fiedler or GCF segmentation of a homogenised mesh, with the labels carried back to the
//! caller's mesh: the Fiedler paper needs "an edge-length homogeneous triangle set" (its Fig. 10
//! shows it failing without), which CAD tessellations and adaptively refined meshes are not;
//! the GCF method's metric and affinity are computed per vertex too, so a region sampled 30
//! times more densely weighs 30 times more in its embedding and k-means.
//!
//! The input is remeshed isotropically ([`crate::geometry::isotropic_remeshing::isotropic_remesh`]), segmented, and every element
//! of the caller's mesh then takes a label from the remeshed surface by closest point:
//! a face the label of the remeshed face nearest to its centroid, a vertex the label of the
//! remeshed face nearest to it (at a segment boundary the nearest point lies on the edge or
//! vertex two segments share; ties go to the remeshed face of lowest index). The Fiedler value
//! of a vertex is the remeshed Fiedler vector interpolated (barycentrically) at its nearest
//! point (NaN after the GCF method, which has none). Segments that no face of the caller's
//! mesh receives are dropped and the rest renumbered in order, so labels are 0..count-1 as
//! always. Unreferenced vertices get `NO_LABEL` and NaN.
//!
//! Progress: the remesher's stages (see [`crate::geometry::isotropic_remeshing`]), the segmentation's,
//! then "transfer labels", reported every few thousand closest-point queries; a cancel at any
//! of them ends the call with `ErrorKind::Cancelled` and nothing computed is kept.

use crate::error::{Result, try_vec};
use crate::fiedler::segmentation::{FiedlerParams, Segmentation, SpectrumCache, fiedler_segment};
use crate::gcf::metric::compute_gcf_metric;
use crate::gcf::segmentation::{GcfParams, gcf_segment};
use crate::geometry::isotropic_remeshing::{
    RemeshParams, Remeshed, SurfaceLocator, isotropic_remesh_with_progress,
};
use crate::geometry::mesh::{Mesh, NO_LABEL};
use crate::progress::Progress;
use glam::DVec3;

/// Closest-point queries between two progress reports while the labels are carried back.
const TRANSFER_REPORT_EVERY: usize = 4096;

/// The result: labels for the caller's mesh, and the remeshed mesh with its own segmentation
/// (whose profile and components describe the remeshed mesh).
pub struct HomogenisedSegmentation {
    pub segmentation: Segmentation,
    pub remeshed: Remeshed,
    pub remeshed_segmentation: Segmentation,
}

/// Remeshes, segments with the Fiedler method, and carries the labels back (see the module
/// doc). Progress: remeshing 0–20 %, segmentation 20–95 %, transfer 95–100 %.
pub fn fiedler_segment_homogenised(
    mesh: &Mesh,
    params: &FiedlerParams,
    remesh: &RemeshParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<HomogenisedSegmentation> {
    segment_homogenised(mesh, remesh, memory_limit, 0.2, progress, |r, p| {
        fiedler_segment(r, params, &mut SpectrumCache::default(), memory_limit, p)
    })
}

/// Remeshes, computes the GCF metric of the remeshed mesh and segments it (the GCF paper's
/// method), and carries the labels back (see the module doc). The metric belongs to the
/// remeshed mesh and is dropped with it. k = 0 counts the remeshed mesh's parts; the evidence
/// (`gcf_components`, `merged_boundaries`) describes the remeshed mesh, so a component's
/// `automatic_k` may exceed the segments carried back when one reaches no face. Parameters are checked before the remeshing (k against the vertex count after
/// it, by [`gcf_segment`]). Progress: remeshing 0–10 %, the
/// metric 10–85 % (the long part), embedding and k-means 85–95 %, transfer 95–100 %.
pub fn gcf_segment_homogenised(
    mesh: &Mesh,
    params: &GcfParams,
    remesh: &RemeshParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<HomogenisedSegmentation> {
    // Every check now, so that bad parameters fail before the remeshing: the remeshed
    // mesh's vertex count, which bounds k, is not known yet.
    GcfParams { k: 1, ..*params }.validate(mesh)?;
    segment_homogenised(mesh, remesh, memory_limit, 0.1, progress, |r, p| {
        let metric = p.within(0.0, 75.0 / 90.0, |p| {
            compute_gcf_metric(r, &params.metric, memory_limit, p)
        })?;
        p.within(75.0 / 90.0, 1.0, |p| {
            gcf_segment(r, &metric, params, memory_limit, p)
        })
    })
}

/// Remeshes (`remesh_share` of the progress), segments the remeshed mesh with `segment` (up to
/// 95 %), then carries the labels back.
fn segment_homogenised(
    mesh: &Mesh,
    remesh: &RemeshParams,
    memory_limit: usize,
    remesh_share: f32,
    progress: &mut Progress,
    segment: impl FnOnce(&Mesh, &mut Progress) -> Result<Segmentation>,
) -> Result<HomogenisedSegmentation> {
    let remeshed = progress.within(0.0, remesh_share, |p| {
        isotropic_remesh_with_progress(mesh, remesh, memory_limit, p)
    })?;
    let rseg = progress.within(remesh_share, 0.95, |p| segment(&remeshed.mesh, p))?;
    const STAGE: &str = "transfer labels";
    progress.report(0.95, STAGE)?;
    let r = &remeshed.mesh;
    let locator = SurfaceLocator::new(&r.positions, &r.triangles, remeshed.target_edge_length);
    // Queries: a face per centroid, then a vertex per referenced vertex.
    let queries = (mesh.triangles.len() + mesh.n_vertices()).max(1);
    let mut done = 0usize;
    let mut tick = |progress: &mut Progress| -> Result<()> {
        done += 1;
        if done.is_multiple_of(TRANSFER_REPORT_EVERY) {
            let f = 0.95 + 0.05 * done as f32 / queries as f32;
            progress.report(f.min(1.0), STAGE)?;
        }
        Ok(())
    };
    let mut face_labels = try_vec(mesh.triangles.len(), NO_LABEL, "face labels")?;
    for (t, label) in mesh.triangles.iter().zip(face_labels.iter_mut()) {
        tick(progress)?;
        let c = t.iter().map(|&v| mesh.positions[v as usize]).sum::<DVec3>() / 3.0;
        if let Some(h) = locator.closest(c) {
            *label = rseg.face_labels[h.face as usize];
        }
    }
    let mut referenced = vec![false; mesh.n_vertices()];
    for t in &mesh.triangles {
        for &v in t {
            referenced[v as usize] = true;
        }
    }
    let mut vertex_labels = vec![NO_LABEL; mesh.n_vertices()];
    let mut fiedler = vec![f64::NAN; mesh.n_vertices()];
    for v in 0..mesh.n_vertices() {
        tick(progress)?;
        if !referenced[v] {
            continue;
        }
        if let Some(h) = locator.closest(mesh.positions[v]) {
            vertex_labels[v] = rseg.face_labels[h.face as usize];
            let t = r.triangles[h.face as usize];
            fiedler[v] = (0..3)
                .map(|k| h.bary[k] * rseg.fiedler[t[k] as usize])
                .sum();
        }
    }
    // Drop segments no face received; renumber the rest in order.
    let mut used = vec![false; rseg.count];
    for &l in &face_labels {
        if (l as usize) < rseg.count {
            used[l as usize] = true;
        }
    }
    let mut renumber = vec![NO_LABEL; rseg.count];
    let mut count = 0u32;
    for (s, &u) in used.iter().enumerate() {
        if u {
            renumber[s] = count;
            count += 1;
        }
    }
    for l in face_labels.iter_mut().chain(vertex_labels.iter_mut()) {
        if (*l as usize) < rseg.count {
            *l = renumber[*l as usize];
        }
    }
    // A vertex whose nearest remeshed face is of a dropped segment takes an incident face's.
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &v in t {
            if vertex_labels[v as usize] == NO_LABEL {
                vertex_labels[v as usize] = face_labels[f];
            }
        }
    }
    progress.report(1.0, "transfer labels")?;
    Ok(HomogenisedSegmentation {
        segmentation: Segmentation {
            vertex_labels,
            face_labels,
            count: count as usize,
            components: rseg.components.clone(),
            fiedler,
            // The evidence describes the remeshed mesh (its components, its over-segmentation).
            gcf_components: rseg.gcf_components.clone(),
            merged_boundaries: rseg.merged_boundaries.clone(),
            warnings: rseg.warnings.clone(),
        },
        remeshed,
        remeshed_segmentation: rseg,
    })
}
