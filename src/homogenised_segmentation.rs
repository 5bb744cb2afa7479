//! Fiedler segmentation of a homogenised mesh, with the labels carried back to the caller's
//! mesh: the Fiedler paper needs "an edge-length homogeneous triangle set" (its Fig. 10 shows
//! it failing without), which CAD tessellations and adaptively refined meshes are not.
//!
//! The input is remeshed isotropically ([`isotropic_remesh`]), segmented, and every element
//! of the caller's mesh then takes a label from the remeshed surface by closest point:
//! a face the label of the remeshed face nearest to its centroid, a vertex the label of the
//! remeshed face nearest to it (at a segment boundary the nearest point lies on the edge or
//! vertex two segments share; ties go to the remeshed face of lowest index). The Fiedler value
//! of a vertex is the remeshed Fiedler vector interpolated (barycentrically) at its nearest
//! point. Segments that no face of the caller's mesh receives are dropped and the rest
//! renumbered in order, so labels are 0..count-1 as always. Unreferenced vertices get
//! `NO_LABEL` and NaN.

use crate::error::Result;
use crate::fiedler_segmentation::{FiedlerParams, Segmentation, SpectrumCache, fiedler_segment};
use crate::isotropic_remeshing::{RemeshParams, Remeshed, SurfaceLocator, isotropic_remesh};
use crate::mesh::{Mesh, NO_LABEL};
use crate::progress::Progress;
use glam::DVec3;

/// The result: labels for the caller's mesh, and the remeshed mesh with its own segmentation
/// (whose profile and components describe the remeshed mesh).
pub struct HomogenisedSegmentation {
    pub segmentation: Segmentation,
    pub remeshed: Remeshed,
    pub remeshed_segmentation: Segmentation,
}

/// Remeshes, segments, and carries the labels back (see the module doc).
pub fn fiedler_segment_homogenised(
    mesh: &Mesh,
    params: &FiedlerParams,
    remesh: &RemeshParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<HomogenisedSegmentation> {
    progress.report(0.0, "remesh")?;
    let remeshed = isotropic_remesh(mesh, remesh)?;
    let rseg = progress.within(0.2, 0.95, |p| {
        fiedler_segment(
            &remeshed.mesh,
            params,
            &mut SpectrumCache::default(),
            memory_limit,
            p,
        )
    })?;
    progress.report(0.95, "transfer labels")?;
    let r = &remeshed.mesh;
    let locator = SurfaceLocator::new(&r.positions, &r.triangles, remeshed.target_edge_length);
    let mut face_labels: Vec<u32> = mesh
        .triangles
        .iter()
        .map(|t| {
            let c = t.iter().map(|&v| mesh.positions[v as usize]).sum::<DVec3>() / 3.0;
            locator
                .closest(c)
                .map_or(NO_LABEL, |h| rseg.face_labels[h.face as usize])
        })
        .collect();
    let mut referenced = vec![false; mesh.n_vertices()];
    for t in &mesh.triangles {
        for &v in t {
            referenced[v as usize] = true;
        }
    }
    let mut vertex_labels = vec![NO_LABEL; mesh.n_vertices()];
    let mut fiedler = vec![f64::NAN; mesh.n_vertices()];
    for v in 0..mesh.n_vertices() {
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
            gcf_components: vec![],
        },
        remeshed,
        remeshed_segmentation: rseg,
    })
}
