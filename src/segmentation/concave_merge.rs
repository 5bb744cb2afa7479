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
use crate::segmentation::boundary_refinement::{crossings, on_own_scale};
use glam::DVec3;

/// Parameters of [`merge_weak_boundaries`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MergeParams {
    /// Boundaries weaker than this (in the unit of `measure`) are merged.
    pub min_strength: f64,
    /// Merging stops at this many segments.
    pub min_segments: usize,
    /// After the weak boundaries, segments that protrude less than this are merged too
    /// (protrusion: area over the square of the boundary's length; 0: none).
    pub min_protrusion: f64,
    /// How a boundary's strength is measured.
    pub measure: Strength,
}

/// A boundary's strength: the length-weighted mean along its cut edges of
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Strength {
    /// the end vertices' concavities ([`vertex_concavity`]), in radians;
    VertexConcavity,
    /// the end vertices' concavities as [`vertex_concavity`] measures them but with each
    /// face's normal smoothed over the faces around its corners (as the boundary refinement
    /// reads creases), so that the alternating diagonals of a faceted surface of revolution
    /// are not valleys; in radians;
    SmoothedVertexConcavity,
    /// the edges' angular distance 1 − cos α on concave edges (0 on convex ones), normals
    /// smoothed over the faces' corners, over its mean on the mesh
    /// (`boundary_refinement::crossings`): how many times more a boundary bends inwards than
    /// the mesh's edges do on average, a ratio that does not fall with finer tessellation.
    RelativeCrease,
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

/// Each vertex's concavity with smoothed normals ([`Strength::SmoothedVertexConcavity`]).
pub fn smoothed_vertex_concavity(mesh: &Mesh) -> Result<Vec<f64>> {
    let mut kappa = try_vec(mesh.n_vertices(), 0.0f64, "vertex concavities")?;
    for c in crossings(&on_own_scale(mesh)?, 0.0)?.edges {
        // Convex crossings have angular distance 0 (convex weight 0).
        let angle = (1.0 - c.angular).clamp(-1.0, 1.0).acos();
        for v in [c.u, c.v] {
            let k = &mut kappa[v as usize];
            *k = k.max(angle);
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

    fn of_creases(mesh: &Mesh, labels: &[u32], count: usize) -> Result<Self> {
        let mut b = Boundaries {
            count,
            length: try_vec(count * count, 0.0, "boundary lengths")?,
            weighted: try_vec(count * count, 0.0, "boundary concavities")?,
        };
        let crossings = crossings(mesh, 0.0)?;
        for c in &crossings.edges {
            let (la, lb) = (labels[c.f as usize], labels[c.g as usize]);
            if la != lb && la != NO_LABEL && lb != NO_LABEL {
                let w = c.length * c.angular / crossings.mean_angular;
                for (x, y) in [(la, lb), (lb, la)] {
                    b.length[x as usize * count + y as usize] += c.length;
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

/// One boundary between two segments of the input labels and what the merge did with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryStrength {
    /// The input labels on either side (a < b), or the segments they had been merged into.
    pub a: u32,
    pub b: u32,
    /// Its strength when it was merged (or, kept, at the end), in the unit of the measure.
    pub strength: f64,
    /// Merged (the two sides became one segment) or kept.
    pub merged: bool,
}

/// What [`merge_plan`] decided: each input label's new label and the evidence.
#[derive(Clone, Debug, PartialEq)]
pub struct MergePlan {
    /// New label of each input label (`0..count`), numbered in order of the smallest input
    /// label of each merged group, so labels ordered by component stay ordered.
    pub target: Vec<u32>,
    /// Segments after the merge.
    pub count: usize,
    /// The merges in the order made (weakest first), then the boundaries kept.
    pub boundaries: Vec<BoundaryStrength>,
}

impl MergePlan {
    /// Relabels `labels` (input labels or `NO_LABEL`) by the plan.
    pub fn apply(&self, labels: &mut [u32]) {
        for l in labels.iter_mut().filter(|l| **l != NO_LABEL) {
            *l = self.target[*l as usize];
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
    let plan = merge_plan(mesh, face_labels, count, &vec![0; count], params)?;
    let target: Vec<usize> = plan.target.iter().map(|&t| t as usize).collect();
    Ok(renumber(face_labels, &target))
}

/// The merge of [`merge_weak_boundaries`] as a plan, with `group[l]` the group (connected
/// component) of label l: `min_segments` holds per group (a group with fewer labels keeps
/// them). Boundaries only join labels of one group, so groups never merge with each other.
pub fn merge_plan(
    mesh: &Mesh,
    face_labels: &[u32],
    count: usize,
    group: &[u32],
    params: &MergeParams,
) -> Result<MergePlan> {
    // Strengths are angles and protrusion a ratio of an area to a squared length, the same at
    // any scale; on the mesh's own scale normals and squares neither overflow nor underflow.
    let scaled = on_own_scale(mesh)?;
    let mesh = &scaled;
    let mut bounds = match params.measure {
        Strength::VertexConcavity => {
            let kappa = vertex_concavity(mesh)?;
            Boundaries::measure(mesh, face_labels, count, &kappa)?
        }
        Strength::SmoothedVertexConcavity => {
            let kappa = smoothed_vertex_concavity(mesh)?;
            Boundaries::measure(mesh, face_labels, count, &kappa)?
        }
        Strength::RelativeCrease => Boundaries::of_creases(mesh, face_labels, count)?,
    };
    let groups = group.iter().map(|&g| g as usize + 1).max().unwrap_or(0);
    // Segments per group: the labels that label a face.
    let mut has_face = try_vec(count, false, "merge labels")?;
    for &l in face_labels.iter().filter(|&&l| (l as usize) < count) {
        has_face[l as usize] = true;
    }
    let mut alive = vec![0usize; groups];
    for (&g, _) in group.iter().zip(&has_face).filter(|(_, h)| **h) {
        alive[g as usize] += 1;
    }
    let least = params.min_segments.max(1);
    let mut root: Vec<usize> = (0..count).collect();
    let mut boundaries = Vec::new();
    loop {
        let mut weakest: Option<(f64, usize, usize)> = None;
        for a in 0..count {
            if alive[group[a] as usize] <= least {
                continue;
            }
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
                for t in root.iter_mut().filter(|t| **t == b) {
                    *t = a;
                }
                alive[group[a] as usize] -= 1;
                boundaries.push(BoundaryStrength {
                    a: a as u32,
                    b: b as u32,
                    strength: s,
                    merged: true,
                });
            }
            _ => break,
        }
    }
    if params.min_protrusion > 0.0 {
        let mut area = try_vec(count, 0.0f64, "segment areas")?;
        for (t, &l) in face_labels.iter().enumerate() {
            if (l as usize) < count {
                let [a, b, c] = mesh.corners(t);
                area[root[l as usize]] += 0.5 * (b - a).cross(c - a).length();
            }
        }
        while let Some((s, into, from)) =
            least_protruding(&bounds, &area, &alive, group, least, params.min_protrusion)
        {
            bounds.merge(into, from);
            area[into] += area[from];
            area[from] = 0.0;
            for t in root.iter_mut().filter(|t| **t == from) {
                *t = into;
            }
            alive[group[into] as usize] -= 1;
            boundaries.push(BoundaryStrength {
                a: into as u32,
                b: from as u32,
                strength: s,
                merged: true,
            });
        }
    }
    for a in 0..count {
        for b in a + 1..count {
            if let Some(s) = bounds.strength(a, b) {
                boundaries.push(BoundaryStrength {
                    a: a as u32,
                    b: b as u32,
                    strength: s,
                    merged: false,
                });
            }
        }
    }
    // Roots are the smallest label of their group (b merges into a < b), so numbering the
    // roots in increasing order keeps the input's order.
    let mut new_id = vec![NO_LABEL; count];
    let mut next = 0u32;
    for l in 0..count {
        if root[l] == l {
            new_id[l] = next;
            next += 1;
        }
    }
    Ok(MergePlan {
        target: root.iter().map(|&r| new_id[r]).collect(),
        count: next as usize,
        boundaries,
    })
}

/// The segment that protrudes least (area / boundary length², below `bound`; ties: the smaller
/// label) in a group of more than `least` segments, and the neighbour across its weakest
/// boundary: (that boundary's strength, the smaller label, the larger).
fn least_protruding(
    bounds: &Boundaries,
    area: &[f64],
    alive: &[usize],
    group: &[u32],
    least: usize,
    bound: f64,
) -> Option<(f64, usize, usize)> {
    let n = bounds.count;
    let mut best: Option<(f64, usize)> = None;
    for a in 0..n {
        if alive[group[a] as usize] <= least {
            continue;
        }
        let length: f64 = bounds.length[a * n..(a + 1) * n].iter().sum();
        if length <= 0.0 {
            continue;
        }
        let protrusion = area[a] / (length * length);
        if protrusion < bound && best.is_none_or(|b| protrusion < b.0) {
            best = Some((protrusion, a));
        }
    }
    let (_, a) = best?;
    let mut weakest: Option<(f64, usize)> = None;
    for b in 0..n {
        if let Some(s) = bounds.strength(a, b)
            && weakest.is_none_or(|w| s < w.0)
        {
            weakest = Some((s, b));
        }
    }
    let (s, b) = weakest?;
    Some((s, a.min(b), a.max(b)))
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
            min_protrusion: 0.0,
            measure: Strength::VertexConcavity,
        };
        for (fold, kept) in [(1.0, 2), (0.0, 1), (-1.0, 1)] {
            let mesh = folded_grid(6, fold);
            let (labels, count) = merge_weak_boundaries(&mesh, &halves(&mesh), 2, &params).unwrap();
            assert_eq!(count, kept, "fold {fold}");
            assert_eq!(labels.iter().max().copied(), Some(kept as u32 - 1));
        }
    }

    #[test]
    fn the_plan_records_each_boundary_and_keeps_a_least_count_per_group() {
        // Four bands across x on a flat grid: labels 0, 1 in group 0 and 2, 3 in group 1.
        let mesh = folded_grid(8, 0.0);
        let labels: Vec<u32> = (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.corners(f);
                let x = (c[0].x + c[1].x + c[2].x) / 3.0;
                ((x + 4.0) / 2.0).floor().clamp(0.0, 3.0) as u32
            })
            .collect();
        let params = MergeParams {
            min_strength: 0.3,
            min_segments: 1,
            min_protrusion: 0.0,
            measure: Strength::VertexConcavity,
        };
        let plan = merge_plan(&mesh, &labels, 4, &[0, 0, 1, 1], &params).unwrap();
        // Flat everywhere: 0|1 merge, then group 0 is down to its least (one segment) and
        // merges no further; then 2|3.
        assert_eq!(plan.target, vec![0, 0, 1, 1]);
        assert_eq!(plan.count, 2);
        let merged: Vec<(u32, u32)> = plan
            .boundaries
            .iter()
            .filter(|b| b.merged)
            .map(|b| (b.a, b.b))
            .collect();
        assert_eq!(merged, vec![(0, 1), (2, 3)]);
        // With two segments the least per group, nothing merges.
        let keep = MergeParams {
            min_segments: 2,
            ..params
        };
        let plan = merge_plan(&mesh, &labels, 4, &[0, 0, 1, 1], &keep).unwrap();
        assert_eq!((plan.target, plan.count), (vec![0, 1, 2, 3], 4));
        assert!(plan.boundaries.iter().all(|b| !b.merged));
        let mut relabelled = labels.clone();
        let plan = merge_plan(&mesh, &labels, 4, &[0, 0, 1, 1], &params).unwrap();
        plan.apply(&mut relabelled);
        assert!(relabelled.iter().zip(&labels).all(|(r, l)| *r == *l / 2));
    }

    #[test]
    fn a_thin_strip_between_two_valleys_is_merged_by_its_protrusion() {
        // Valleys at x = 0 and at x = 1 (two folds); the strip 0 < x < 1 between them is one
        // square wide and eight long: area 8, boundary 16, protrusion 1/32.
        let n = 8;
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let x = i as f64 - 4.0;
                let z = if x > 1.0 {
                    2.0 * (x - 1.0) + 0.5
                } else if x > 0.0 {
                    0.5 * x
                } else {
                    0.0
                };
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
        let mesh = Mesh::new(p, t).unwrap();
        let labels: Vec<u32> = (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.corners(f);
                let x = (c[0].x + c[1].x + c[2].x) / 3.0;
                if x < 0.0 {
                    0
                } else if x < 1.0 {
                    1
                } else {
                    2
                }
            })
            .collect();
        let mut params = MergeParams {
            min_strength: 0.1,
            min_segments: 1,
            min_protrusion: 0.0,
            measure: Strength::VertexConcavity,
        };
        // Both folds are valleys (0.46 and 0.52 rad): the strip stays on its own.
        let plan = merge_plan(&mesh, &labels, 3, &[0, 0, 0], &params).unwrap();
        assert_eq!(plan.count, 3);
        // Protrusion 1/32 < 0.05: merged, across its weaker boundary (the shallower fold 0|1).
        params.min_protrusion = 0.05;
        let plan = merge_plan(&mesh, &labels, 3, &[0, 0, 0], &params).unwrap();
        assert_eq!((plan.target.clone(), plan.count), (vec![0, 0, 1], 2));
        // The same at any scale.
        let mut big = mesh.clone();
        big.positions.iter_mut().for_each(|q| *q *= 1e150);
        let far = merge_plan(&big, &labels, 3, &[0, 0, 0], &params).unwrap();
        assert_eq!(far.target, plan.target);
    }

    #[test]
    fn smoothed_concavity_sees_a_valley_and_no_ridge() {
        let valley = smoothed_vertex_concavity(&folded_grid(6, 1.0)).unwrap();
        assert!(valley[3] > 0.1, "{valley:?}");
        let ridge = smoothed_vertex_concavity(&folded_grid(6, -1.0)).unwrap();
        assert!(ridge.iter().all(|&x| x.abs() < 1e-12), "{ridge:?}");
    }

    #[test]
    fn merging_stops_at_the_least_count() {
        let mesh = folded_grid(6, 0.0);
        let params = MergeParams {
            min_strength: 1.0,
            min_segments: 2,
            min_protrusion: 0.0,
            measure: Strength::VertexConcavity,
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
            min_protrusion: 0.0,
            measure: Strength::VertexConcavity,
        };
        let (merged, count) = merge_weak_boundaries(&mesh, &labels, 3, &params).unwrap();
        assert_eq!(count, 2);
        for (m, l) in merged.iter().zip(&labels) {
            assert_eq!(*m, (*l > 0) as u32);
        }
    }
}
