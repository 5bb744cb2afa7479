//! Merging segments whose common boundary is not a concave crease: the minima rule (Hoffman
//! and Richards 1984: people divide shapes along lines of negative curvature minima), which is
//! where PSB's human segmentations cut. An over-segmentation is merged, weakest boundary
//! first, until every boundary left runs along a concave crease, so the count of parts comes
//! from the shape rather than from k.
//!
//! Concavity of a vertex: the largest dihedral angle (the angle between the two face
//! normals, 0 for a flat edge) among the concave edges around it; an edge is concave (a
//! valley) when the far corner of one face lies above the other face's plane. A cut drawn by
//! clustering zigzags across faces next to the crease rather than along its edges, and every
//! vertex of such a zigzag touches a crease edge, so the vertex measure sees the crease the
//! edges of the cut miss. Strength of a boundary between two segments: the length-weighted
//! mean over its cut edges of their end vertices' concavities, in radians. Convex and flat
//! edges count as 0, so a boundary across a smooth or bulging region is weak whatever its
//! length.

use crate::error::{Result, try_vec};
use crate::geometry::mesh::{Mesh, NO_LABEL, edge_incidences};
use glam::DVec3;

/// Parameters of [`merge_weak_boundaries`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MergeParams {
    /// Boundaries weaker than this (mean concavity along the boundary, radians) are merged.
    pub min_strength: f64,
    /// Merging stops at this many segments.
    pub min_segments: usize,
}

/// Each vertex's concavity in radians (module doc); 0 where no concave edge touches it.
pub fn vertex_concavity(mesh: &Mesh) -> Result<Vec<f64>> {
    let mut kappa = try_vec(mesh.n_vertices(), 0.0f64, "vertex concavities")?;
    let normal = |t: usize| {
        let [a, b, c] = mesh.corners(t);
        (b - a).cross(c - a).normalize_or_zero()
    };
    for (a, b, f, g) in interior_edges(mesh)? {
        let (nf, ng) = (normal(f), normal(g));
        if nf == DVec3::ZERO || ng == DVec3::ZERO {
            continue;
        }
        let far = far_corner(mesh.triangles[g], a, b);
        let p = mesh.positions[a as usize];
        let valley = nf.dot(mesh.positions[far as usize] - p) > 0.0;
        if valley {
            let angle = nf.dot(ng).clamp(-1.0, 1.0).acos();
            for v in [a, b] {
                let k = &mut kappa[v as usize];
                *k = k.max(angle);
            }
        }
    }
    Ok(kappa)
}

/// The manifold interior edges (a, b) with their two faces: at a border or a non-manifold
/// edge "the other face" is not defined.
pub(crate) fn interior_edges(mesh: &Mesh) -> Result<Vec<(u32, u32, usize, usize)>> {
    let inc = edge_incidences(&mesh.triangles)?;
    let mut edges = Vec::new();
    let mut i = 0;
    while i < inc.len() {
        let mut j = i;
        while j < inc.len() && inc[j].0 == inc[i].0 && inc[j].1 == inc[i].1 {
            j += 1;
        }
        if j - i == 2 {
            edges.push((inc[i].0, inc[i].1, inc[i].2 as usize, inc[i + 1].2 as usize));
        }
        i = j;
    }
    Ok(edges)
}

fn far_corner(tri: [u32; 3], a: u32, b: u32) -> u32 {
    tri.into_iter().find(|&v| v != a && v != b).unwrap_or(a)
}

/// Length and concavity-weighted length of the cut edges between each pair of labels
/// (`count` × `count`, symmetric).
struct Boundaries {
    count: usize,
    length: Vec<f64>,
    weighted: Vec<f64>,
}

impl Boundaries {
    fn measure(mesh: &Mesh, labels: &[u32], count: usize, kappa: &[f64]) -> Result<Self> {
        let mut b = Boundaries {
            count,
            length: try_vec(count * count, 0.0, "boundary lengths")?,
            weighted: try_vec(count * count, 0.0, "boundary concavities")?,
        };
        for (u, v, f, g) in interior_edges(mesh)? {
            let (la, lb) = (labels[f], labels[g]);
            if la != lb && la != NO_LABEL && lb != NO_LABEL {
                let (u, v) = (u as usize, v as usize);
                let len = mesh.positions[u].distance(mesh.positions[v]);
                let w = len * 0.5 * (kappa[u] + kappa[v]);
                for (x, y) in [(la, lb), (lb, la)] {
                    b.length[x as usize * count + y as usize] += len;
                    b.weighted[x as usize * count + y as usize] += w;
                }
            }
        }
        Ok(b)
    }

    fn strength(&self, a: usize, b: usize) -> Option<f64> {
        let l = self.length[a * self.count + b];
        (l > 0.0).then(|| self.weighted[a * self.count + b] / l)
    }

    /// Folds label `from`'s boundaries into `into`'s.
    fn merge(&mut self, into: usize, from: usize) {
        let n = self.count;
        for c in 0..n {
            if c == into || c == from {
                continue;
            }
            for m in [&mut self.length, &mut self.weighted] {
                m[into * n + c] += m[from * n + c];
                m[c * n + into] = m[into * n + c];
                m[from * n + c] = 0.0;
                m[c * n + from] = 0.0;
            }
        }
        for m in [&mut self.length, &mut self.weighted] {
            m[into * n + from] = 0.0;
            m[from * n + into] = 0.0;
        }
    }
}

/// Merges the segments of `face_labels` (labels `0..count`, `NO_LABEL` for none) across
/// their weakest boundaries until each remaining boundary has at least `min_strength` or
/// `min_segments` are left; returns the new face labels, renumbered `0..` in order of first
/// face, and their count. Segments that touch no other keep their label. Ties go to the
/// smaller label pair, so the result depends on nothing but the mesh and the labels.
pub fn merge_weak_boundaries(
    mesh: &Mesh,
    face_labels: &[u32],
    count: usize,
    params: &MergeParams,
) -> Result<(Vec<u32>, usize)> {
    let kappa = vertex_concavity(mesh)?;
    let mut bounds = Boundaries::measure(mesh, face_labels, count, &kappa)?;
    let mut target: Vec<usize> = (0..count).collect();
    let mut alive = count;
    while alive > params.min_segments.max(1) {
        let mut weakest: Option<(f64, usize, usize)> = None;
        for a in 0..count {
            for b in a + 1..count {
                if let Some(s) = bounds.strength(a, b)
                    && weakest.is_none_or(|w| s < w.0)
                {
                    weakest = Some((s, a, b));
                }
            }
        }
        match weakest {
            Some((s, a, b)) if s < params.min_strength => {
                bounds.merge(a, b);
                for t in target.iter_mut().filter(|t| **t == b) {
                    *t = a;
                }
                alive -= 1;
            }
            _ => break,
        }
    }
    Ok(renumber(face_labels, &target))
}

fn renumber(face_labels: &[u32], target: &[usize]) -> (Vec<u32>, usize) {
    let mut new_id = vec![NO_LABEL; target.len()];
    let mut next = 0u32;
    let labels = face_labels
        .iter()
        .map(|&l| {
            if l == NO_LABEL {
                return NO_LABEL;
            }
            let t = target[l as usize];
            if new_id[t] == NO_LABEL {
                new_id[t] = next;
                next += 1;
            }
            new_id[t]
        })
        .collect();
    (labels, next as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat grid of n × n squares in the plane z = 0 (normals +z), optionally folded along
    /// x = n/2 into a valley (the right half rises) or a ridge (the right half falls).
    fn folded_grid(n: usize, fold: f64) -> Mesh {
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let x = i as f64 - n as f64 / 2.0;
                let z = if x > 0.0 { fold * x } else { 0.0 };
                p.push(DVec3::new(x, j as f64, z));
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut t = Vec::new();
        for j in 0..n {
            for i in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(p, t).unwrap()
    }

    /// Left half of the grid label 0, right half label 1.
    fn halves(mesh: &Mesh) -> Vec<u32> {
        (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.corners(f);
                ((c[0].x + c[1].x + c[2].x) > 0.0) as u32
            })
            .collect()
    }

    #[test]
    fn a_valley_vertex_has_the_fold_angle_and_a_ridge_none() {
        let valley = folded_grid(4, 1.0);
        let k = vertex_concavity(&valley).unwrap();
        // The fold line x = 0 (i = 2): the dihedral angle between z = 0 and z = x is 45°.
        for j in 0..=4 {
            assert!((k[j * 5 + 2] - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        }
        assert!(k[0].abs() < 1e-12 && k[4].abs() < 1e-12);
        let ridge = folded_grid(4, -1.0);
        assert!(
            vertex_concavity(&ridge)
                .unwrap()
                .iter()
                .all(|&x| x.abs() < 1e-12)
        );
    }

    #[test]
    fn a_cut_along_a_valley_stays_and_across_flat_or_ridge_goes() {
        let params = MergeParams {
            min_strength: 0.3,
            min_segments: 1,
        };
        for (fold, kept) in [(1.0, 2), (0.0, 1), (-1.0, 1)] {
            let mesh = folded_grid(6, fold);
            let (labels, count) = merge_weak_boundaries(&mesh, &halves(&mesh), 2, &params).unwrap();
            assert_eq!(count, kept, "fold {fold}");
            assert_eq!(labels.iter().max().copied(), Some(kept as u32 - 1));
        }
    }

    #[test]
    fn merging_stops_at_the_least_count() {
        let mesh = folded_grid(6, 0.0);
        let params = MergeParams {
            min_strength: 1.0,
            min_segments: 2,
        };
        let (_, count) = merge_weak_boundaries(&mesh, &halves(&mesh), 2, &params).unwrap();
        assert_eq!(count, 2);
    }

    #[test]
    fn the_weakest_boundary_goes_first() {
        // Three bands across x: a valley at x = 0 between bands 0|1, flat between 1|2.
        let mesh = folded_grid(6, 1.0);
        let labels: Vec<u32> = (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.corners(f);
                let x = (c[0].x + c[1].x + c[2].x) / 3.0;
                if x < 0.0 {
                    0
                } else if x < 1.5 {
                    1
                } else {
                    2
                }
            })
            .collect();
        let params = MergeParams {
            min_strength: 0.3,
            min_segments: 1,
        };
        let (merged, count) = merge_weak_boundaries(&mesh, &labels, 3, &params).unwrap();
        assert_eq!(count, 2);
        for (m, l) in merged.iter().zip(&labels) {
            assert_eq!(*m, (*l > 0) as u32);
        }
    }
}
