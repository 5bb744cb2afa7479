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
//! length. A segment walled in by cuts that are all concave (a slice of a neck, which is
//! concave along its whole length) is no part either: after the weak boundaries, neighbouring
//! segments that both protrude little (area over boundary length squared) merge, the slices of
//! one neck becoming the neck, and then segments that protrude less still merge across their
//! weakest boundary.

use crate::error::{Result, try_vec};
use crate::geometry::mesh::{Mesh, NO_LABEL, edge_incidences};
use crate::segmentation::boundary_refinement::{crossings, on_own_scale};
use glam::DVec3;
use std::collections::BTreeMap;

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
    /// Before that, two neighbouring segments that both protrude less than this merge, weakest
    /// boundary first (0: none): a tube cut into slices is one part cut more than once.
    pub slice_protrusion: f64,
    /// How a boundary's strength is measured.
    pub measure: Strength,
    /// Only segments next to each other in label order merge (a group's labels being
    /// `first..first + n`): the Fiedler bands, ordered by the Fiedler value, so that the cuts
    /// kept are still thresholds.
    pub neighbours_only: bool,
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
    smoothed_concavity_on_own_scale(&on_own_scale(mesh)?)
}

/// [`smoothed_vertex_concavity`] of a mesh already on its own scale (`on_own_scale`).
fn smoothed_concavity_on_own_scale(mesh: &Mesh) -> Result<Vec<f64>> {
    let mut kappa = try_vec(mesh.n_vertices(), 0.0f64, "vertex concavities")?;
    for c in crossings(mesh, 0.0)?.edges {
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

/// Length and concavity-weighted length of the cut edges between each pair of labels that
/// touch, keyed (smaller, larger): sparse, since a mesh of many components has many labels and
/// few of them touch.
struct Boundaries {
    pairs: BTreeMap<(u32, u32), (f64, f64)>,
}

impl Boundaries {
    fn add(&mut self, la: u32, lb: u32, len: f64, weighted: f64) {
        if la != lb && la != NO_LABEL && lb != NO_LABEL {
            let e = self.pairs.entry((la.min(lb), la.max(lb))).or_default();
            e.0 += len;
            e.1 += weighted;
        }
    }

    fn measure(mesh: &Mesh, labels: &[u32], kappa: &[f64]) -> Result<Self> {
        let mut b = Boundaries {
            pairs: BTreeMap::new(),
        };
        for (u, v, f, g) in interior_edges(mesh)? {
            let (u, v) = (u as usize, v as usize);
            let len = mesh.positions[u].distance(mesh.positions[v]);
            b.add(labels[f], labels[g], len, len * 0.5 * (kappa[u] + kappa[v]));
        }
        Ok(b)
    }

    fn of_creases(mesh: &Mesh, labels: &[u32]) -> Result<Self> {
        let mut b = Boundaries {
            pairs: BTreeMap::new(),
        };
        let crossings = crossings(mesh, 0.0)?;
        for c in &crossings.edges {
            let w = c.length * c.angular / crossings.mean_angular;
            b.add(labels[c.f as usize], labels[c.g as usize], c.length, w);
        }
        Ok(b)
    }

    /// The boundaries in increasing order of their label pair, with their strengths.
    fn strengths(&self) -> impl Iterator<Item = ((u32, u32), f64)> + '_ {
        self.pairs
            .iter()
            .filter(|(_, (l, _))| *l > 0.0)
            .map(|(&k, &(l, w))| (k, w / l))
    }

    /// Folds label `from`'s boundaries into `into`'s.
    fn merge(&mut self, into: u32, from: u32) {
        let moved: Vec<((u32, u32), (f64, f64))> = self
            .pairs
            .iter()
            .filter(|(k, _)| k.0 == from || k.1 == from)
            .map(|(&k, &v)| (k, v))
            .collect();
        for ((a, b), (l, w)) in moved {
            self.pairs.remove(&(a, b));
            let other = if a == from { b } else { a };
            self.add(into, other, l, w);
        }
    }
}

/// The automatic count's merge (k = 0): boundaries of mean vertex concavity on smoothed
/// normals below 0.06 rad (3.4°) go; then neighbouring segments that both protrude less than
/// 0.07 merge (a tube cut into slices is one part cut more than once: a slice of a neck
/// protrudes its width over 8π times its radius, a square patch walled in by cuts 1/16); then
/// segments that protrude less than 0.04 (a slice narrower than its radius; a disc is 1/4π, a
/// cap 1/2π, a limb more); at least two segments stay per component. Chosen on PSB's
/// development meshes from an over-segmentation into 15 (docs/quality.md, the merge's sweep):
/// a single bound of 0.07 merged the short limb segments people keep (an armadillo's upper
/// arm), one of 0.04 alone left a neck cut into slices as several parts.
pub const AUTOMATIC_MERGE: MergeParams = MergeParams {
    min_strength: 0.06,
    min_segments: 2,
    min_protrusion: 0.04,
    slice_protrusion: 0.07,
    measure: Strength::SmoothedVertexConcavity,
    neighbours_only: false,
};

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
    /// Per connected component (group) in increasing order: its merges in the order made,
    /// then its boundaries kept.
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
    let bounds = match params.measure {
        Strength::VertexConcavity => {
            let kappa = vertex_concavity(mesh)?;
            Boundaries::measure(mesh, face_labels, &kappa)?
        }
        Strength::SmoothedVertexConcavity => {
            let kappa = smoothed_concavity_on_own_scale(mesh)?;
            Boundaries::measure(mesh, face_labels, &kappa)?
        }
        Strength::RelativeCrease => Boundaries::of_creases(mesh, face_labels)?,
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
    let mut area = try_vec(count, 0.0f64, "segment areas")?;
    for (t, &l) in face_labels.iter().enumerate() {
        if (l as usize) < count {
            let [a, b, c] = mesh.corners(t);
            area[l as usize] += 0.5 * (b - a).cross(c - a).length();
        }
    }
    // Each group on its own (boundaries never join two), so that a mesh of many components
    // costs the sum of its components' merges, not their square.
    let mut by_group: BTreeMap<u32, Boundaries> = BTreeMap::new();
    for (&(a, b), &v) in &bounds.pairs {
        let g = by_group
            .entry(group[a as usize])
            .or_insert_with(|| Boundaries {
                pairs: BTreeMap::new(),
            });
        g.pairs.insert((a, b), v);
    }
    let mut state = State {
        area,
        alive,
        parent: (0..count as u32).collect(),
        boundaries: Vec::new(),
    };
    for (g, bounds) in by_group {
        state.merge_group(g as usize, bounds, least, params);
    }
    let State {
        parent, boundaries, ..
    } = state;
    // Each label's root: the smallest label of its merged group (b merges into a < b).
    let mut root = parent;
    for l in 0..count {
        root[l] = root[root[l] as usize];
    }
    // Roots are the smallest label of their group (b merges into a < b), so numbering the
    // roots in increasing order keeps the input's order.
    let mut new_id = try_vec(count, NO_LABEL, "merged labels")?;
    let mut next = 0u32;
    for l in 0..count {
        if root[l] as usize == l {
            new_id[l] = next;
            next += 1;
        }
    }
    Ok(MergePlan {
        target: root.iter().map(|&r| new_id[r as usize]).collect(),
        count: next as usize,
        boundaries,
    })
}

/// The merge in progress: areas and live segments per group, each label's parent (the label
/// it merged into, smaller than it; itself for a root), the evidence so far.
struct State {
    area: Vec<f64>,
    alive: Vec<usize>,
    parent: Vec<u32>,
    boundaries: Vec<BoundaryStrength>,
}

impl State {
    /// The merge of one group's boundaries: the weak boundaries, weakest first (ties: the
    /// smaller label pair), then the segments that do not protrude, least first, each across
    /// its weakest boundary; then the boundaries kept, as evidence.
    fn merge_group(
        &mut self,
        g: usize,
        mut bounds: Boundaries,
        least: usize,
        params: &MergeParams,
    ) {
        let chain = params.neighbours_only;
        while self.alive[g] > least {
            let allowed = bounds
                .strengths()
                .filter(|&((a, b), _)| !chain || self.next_to(a, b));
            match weakest(allowed) {
                Some(((a, b), s)) if s < params.min_strength => self.merge(&mut bounds, g, a, b, s),
                _ => break,
            }
        }
        while params.slice_protrusion > 0.0 && self.alive[g] > least {
            let protrusion = self.protrusions(&bounds);
            let flat = |a: u32| {
                protrusion
                    .get(&a)
                    .is_some_and(|&p| p < params.slice_protrusion)
            };
            let slices = bounds
                .strengths()
                .filter(|&((a, b), _)| flat(a) && flat(b) && (!chain || self.next_to(a, b)));
            match weakest(slices) {
                Some(((a, b), s)) => self.merge(&mut bounds, g, a, b, s),
                None => break,
            }
        }
        while params.min_protrusion > 0.0 && self.alive[g] > least {
            let flattest = self
                .protrusions(&bounds)
                .into_iter()
                .map(|(a, p)| (p, a))
                .filter(|&(p, _)| p < params.min_protrusion)
                .fold(None, |f: Option<(f64, u32)>, x| {
                    if f.is_none_or(|f| x.0 < f.0) {
                        Some(x)
                    } else {
                        f
                    }
                });
            let Some((_, a)) = flattest else { break };
            let around = bounds
                .strengths()
                .filter(|&((x, y), _)| (x == a || y == a) && (!chain || self.next_to(x, y)));
            let Some(((x, y), s)) = weakest(around) else {
                break;
            };
            self.merge(&mut bounds, g, x, y, s);
        }
        for ((a, b), s) in bounds.strengths() {
            self.boundaries.push(BoundaryStrength {
                a,
                b,
                strength: s,
                merged: false,
            });
        }
    }

    /// Each live segment's protrusion: its area over the square of its boundary's length
    /// (segments without a boundary are left out).
    fn protrusions(&self, bounds: &Boundaries) -> BTreeMap<u32, f64> {
        let mut perimeter: BTreeMap<u32, f64> = BTreeMap::new();
        for (&(a, b), &(l, _)) in &bounds.pairs {
            *perimeter.entry(a).or_default() += l;
            *perimeter.entry(b).or_default() += l;
        }
        perimeter
            .into_iter()
            .filter(|&(_, p)| p > 0.0)
            .map(|(a, p)| (a, self.area[a as usize] / (p * p)))
            .collect()
    }

    /// Whether roots a < b are next to each other: every label between them merged.
    fn next_to(&self, a: u32, b: u32) -> bool {
        (a + 1..b).all(|r| self.parent[r as usize] != r)
    }

    /// Merges `from` into `into` (< `from`) across a boundary of `strength`.
    fn merge(&mut self, bounds: &mut Boundaries, g: usize, into: u32, from: u32, strength: f64) {
        bounds.merge(into, from);
        self.area[into as usize] += self.area[from as usize];
        self.area[from as usize] = 0.0;
        self.parent[from as usize] = into;
        self.alive[g] -= 1;
        self.boundaries.push(BoundaryStrength {
            a: into,
            b: from,
            strength,
            merged: true,
        });
    }
}

/// The weakest of some boundaries (the first on ties).
fn weakest(strengths: impl Iterator<Item = ((u32, u32), f64)>) -> Option<((u32, u32), f64)> {
    strengths.fold(None, |w, (k, s)| {
        if w.is_none_or(|w: ((u32, u32), f64)| s < w.1) {
            Some((k, s))
        } else {
            w
        }
    })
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

    /// A grid of n × n unit squares, x from -n/2 to n/2, at height z = height(x) (normals up
    /// where it is flat).
    fn grid(n: usize, height: impl Fn(f64) -> f64) -> Mesh {
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let x = i as f64 - n as f64 / 2.0;
                p.push(DVec3::new(x, j as f64, height(x)));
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

    /// A flat grid in the plane z = 0, optionally folded along x = 0 into a valley (the right
    /// half rises) or a ridge (the right half falls).
    fn folded_grid(n: usize, fold: f64) -> Mesh {
        grid(n, |x| if x > 0.0 { fold * x } else { 0.0 })
    }

    /// Each face's label from the x of its centroid.
    fn labels_by_x(mesh: &Mesh, label: impl Fn(f64) -> u32) -> Vec<u32> {
        (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.corners(f);
                label((c[0].x + c[1].x + c[2].x) / 3.0)
            })
            .collect()
    }

    /// Left half of the grid label 0, right half label 1.
    fn halves(mesh: &Mesh) -> Vec<u32> {
        labels_by_x(mesh, |x| (x > 0.0) as u32)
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
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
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
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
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
        let mesh = grid(8, |x| {
            if x > 1.0 {
                2.0 * (x - 1.0) + 0.5
            } else if x > 0.0 {
                0.5 * x
            } else {
                0.0
            }
        });
        let labels = labels_by_x(&mesh, |x| (x.floor() + 1.0).clamp(0.0, 2.0) as u32);
        let mut params = MergeParams {
            min_strength: 0.1,
            min_segments: 1,
            min_protrusion: 0.0,
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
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
    fn neighbouring_slices_merge_into_one_part_before_protrusion() {
        // Valleys at x = 0, 1 and 2 of 0.2, 0.6 and 0.25 rad: two strips one square wide and
        // eight long (protrusion 1/32 each) between the flat sides x < 0 and x > 2.
        let slope = [0.0, 0.2f64.tan(), 0.8f64.tan(), 1.05f64.tan()];
        // Each kink adds the slope change from it onwards.
        let mesh = grid(8, |x| {
            slope
                .windows(2)
                .enumerate()
                .map(|(s, w)| (w[1] - w[0]) * (x - s as f64).max(0.0))
                .sum()
        });
        let labels = labels_by_x(&mesh, |x| (x.floor() + 1.0).clamp(0.0, 3.0) as u32);
        let mut params = MergeParams {
            min_strength: 0.1,
            min_segments: 1,
            min_protrusion: 0.05,
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
        };
        // Protrusion alone: each strip goes to its side across its weaker valley.
        let plan = merge_plan(&mesh, &labels, 4, &[0; 4], &params).unwrap();
        assert_eq!((plan.target, plan.count), (vec![0, 0, 1, 1], 2));
        // Slices first: the two strips are one part cut twice (protrusion 1/16 once joined,
        // above the bound), so they merge with each other and the part stays.
        params.slice_protrusion = 0.05;
        let plan = merge_plan(&mesh, &labels, 4, &[0; 4], &params).unwrap();
        assert_eq!((plan.target, plan.count), (vec![0, 1, 1, 2], 3));
        assert!(
            plan.boundaries
                .iter()
                .any(|b| b.merged && (b.a, b.b) == (1, 2))
        );
        // Neighbours only (the Fiedler bands) changes nothing here: 1 and 2 are neighbours.
        params.neighbours_only = true;
        let chained = merge_plan(&mesh, &labels, 4, &[0; 4], &params).unwrap();
        assert_eq!(chained.target, vec![0, 1, 1, 2]);
    }

    #[test]
    fn many_components_cost_what_their_boundaries_cost() {
        // 20 000 separate flat squares of two triangles, each triangle its own label, each
        // square its own group: 40 000 labels (a dense table of pairs would be 25 GB).
        let squares = 20_000u32;
        let mut p = Vec::new();
        let mut t = Vec::new();
        for q in 0..squares {
            let x = 3.0 * q as f64;
            let v = p.len() as u32;
            p.extend([
                DVec3::new(x, 0.0, 0.0),
                DVec3::new(x + 1.0, 0.0, 0.0),
                DVec3::new(x + 1.0, 1.0, 0.0),
                DVec3::new(x, 1.0, 0.0),
            ]);
            t.push([v, v + 1, v + 2]);
            t.push([v, v + 2, v + 3]);
        }
        let mesh = Mesh::new(p, t).unwrap();
        let labels: Vec<u32> = (0..2 * squares).collect();
        let group: Vec<u32> = (0..2 * squares).map(|l| l / 2).collect();
        let params = MergeParams {
            min_strength: 0.1,
            min_segments: 1,
            min_protrusion: 0.0,
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
        };
        let plan = merge_plan(&mesh, &labels, labels.len(), &group, &params).unwrap();
        assert_eq!(plan.count, squares as usize);
        assert!(
            plan.target
                .iter()
                .enumerate()
                .all(|(l, &t)| t as usize == l / 2)
        );
        // Two per group kept: nothing merges.
        let keep = MergeParams {
            min_segments: 2,
            ..params
        };
        let plan = merge_plan(&mesh, &labels, labels.len(), &group, &keep).unwrap();
        assert_eq!(plan.count, 2 * squares as usize);
    }

    #[test]
    fn neighbours_only_merges_consecutive_labels() {
        // Bands 0 | 1 | 2 across x on a flat grid, numbered 0, 2, 1: the flat boundaries are
        // 0|2 and 2|1, whose labels are not next to each other but for 1|2.
        let mesh = folded_grid(6, 0.0);
        let labels: Vec<u32> = (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.corners(f);
                let x = (c[0].x + c[1].x + c[2].x) / 3.0;
                if x < -1.0 {
                    0
                } else if x < 1.0 {
                    2
                } else {
                    1
                }
            })
            .collect();
        let mut params = MergeParams {
            min_strength: 0.3,
            min_segments: 1,
            min_protrusion: 0.0,
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
        };
        let free = merge_plan(&mesh, &labels, 3, &[0, 0, 0], &params).unwrap();
        assert_eq!(free.count, 1);
        params.neighbours_only = true;
        let chain = merge_plan(&mesh, &labels, 3, &[0, 0, 0], &params).unwrap();
        // 1|2 merges; then 0 and the merged 1 are next to each other: all one.
        assert_eq!(chain.count, 1);
        let first: Vec<(u32, u32)> = chain.boundaries.iter().map(|b| (b.a, b.b)).collect();
        assert_eq!(first[0], (1, 2));
        // Labels 0 and 2 alone (1 elsewhere, touching nothing) are not neighbours: kept.
        let two: Vec<u32> = labels.iter().map(|&l| if l == 1 { 2 } else { l }).collect();
        let kept = merge_plan(&mesh, &two, 3, &[0, 0, 0], &params).unwrap();
        assert_eq!(kept.count, 3);
        assert!(kept.boundaries.iter().all(|b| !b.merged));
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
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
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
            slice_protrusion: 0.0,
            measure: Strength::VertexConcavity,
            neighbours_only: false,
        };
        let (merged, count) = merge_weak_boundaries(&mesh, &labels, 3, &params).unwrap();
        assert_eq!(count, 2);
        for (m, l) in merged.iter().zip(&labels) {
            assert_eq!(*m, (*l > 0) as u32);
        }
    }
}
