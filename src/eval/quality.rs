//! How far one per-face labeling of a mesh is from another: the four measures of the Princeton
//! Segmentation Benchmark (Chen, Golovinskiy, Funkhouser, *A Benchmark for 3D Mesh
//! Segmentation*, SIGGRAPH 2009), as its evaluation program computes them. Labels are any
//! `u32` values (only equality matters, so every measure is invariant under renaming the
//! labels of either side); `a` is the segmentation under test (the paper's S1), `b` the
//! reference (S2). All are 0 for identical labelings and grow with disagreement.
//!
//! - **Rand Index error** 1 − RI over unordered face pairs, by face *count* (as the benchmark):
//!   [Σ_i C(a_i, 2) + Σ_j C(b_j, 2) − 2 Σ_ij C(n_ij, 2)] / C(n, 2) from the contingency table
//!   n_ij (faces with label i in `a` and j in `b`; a_i, b_j its margins). In [0, 1].
//! - **Hamming distance** by face *area*: DH(a ⇒ b) = Σ_j |B_j \ A_{best(j)}|, with A_{best(j)}
//!   the segment of `a` overlapping B_j most; missing rate Rm = DH(a ⇒ b) / area, false-alarm
//!   rate Rf = DH(b ⇒ a) / area, distance (Rm + Rf) / 2. Over-segmenting `a` raises Rm,
//!   under-segmenting raises Rf. (When the mesh has no area, every face weighs 1.)
//! - **Consistency errors** by face *count*: E(a, b, f) = 1 − |A(f) ∩ B(f)| / |A(f)| with A(f)
//!   the segment of `a` holding face f; GCE = min(Σ_f E(a,b,f), Σ_f E(b,a,f)) / n and
//!   LCE = Σ_f min(E(a,b,f), E(b,a,f)) / n. Both are 0 when one labeling refines the other.
//! - **Cut discrepancy**: the cut vertices of a labeling are the endpoints of its cut edges
//!   (edges whose incident faces carry more than one label; boundary edges never cut). Each
//!   side's cut vertices are measured against the other's cut set by *graph geodesic*
//!   distance (Dijkstra along mesh edges with Euclidean edge lengths, the benchmark's
//!   distance), and CD = (Σ_{v∈C_a} d(v, C_b) + Σ_{v∈C_b} d(v, C_a)) / (|C_a| + |C_b|) / r̄:
//!   the mean over both sides' cut vertices pooled, as the benchmark program computes it (the
//!   paper's formula sums the two directional means instead, twice this when |C_a| = |C_b|).
//!   r̄, the average radius, is the area-weighted mean distance of the face centroids to the
//!   area centroid of the surface. CD is 0 when neither side has a cut, and +∞ when a cut
//!   vertex cannot reach any cut of the other side (one side has no cut, or has none in
//!   that connected component).

use crate::error::{Error, Result, try_vec};
use crate::geometry::mesh::{Mesh, NO_LABEL, edge_incidences};
use glam::DVec3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The benchmark's measures between labelings `a` (under test) and `b` (reference), plus the
/// counts behind them.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Quality {
    /// 1 − Rand Index over face pairs (face counts).
    pub rand_index_error: f64,
    /// (missing_rate + false_alarm_rate) / 2 (face areas).
    pub hamming_distance: f64,
    /// Rm = DH(a ⇒ b) / area.
    pub missing_rate: f64,
    /// Rf = DH(b ⇒ a) / area.
    pub false_alarm_rate: f64,
    /// Global Consistency Error (face counts).
    pub gce: f64,
    /// Local Consistency Error (face counts).
    pub lce: f64,
    /// Pooled mean graph-geodesic distance between the two sides' cut vertices over the
    /// average radius; 0 without cuts, +∞ when a cut cannot reach the other side's.
    pub cut_discrepancy: f64,
    /// Distinct labels in `a` and in `b`.
    pub n_segments_a: usize,
    pub n_segments_b: usize,
    /// Cut vertices of `a` and of `b`.
    pub n_cut_vertices_a: usize,
    pub n_cut_vertices_b: usize,
    /// The average radius r̄ that normalises the cut discrepancy.
    pub average_radius: f64,
}

/// Checks that both labelings have one label per face.
pub fn validate_labels(mesh: &Mesh, a: &[u32], b: &[u32]) -> Result<()> {
    let n = mesh.triangles.len();
    for (name, l) in [("labels_a", a), ("labels_b", b)] {
        if l.len() != n {
            return Err(Error::invalid_argument(format!(
                "{name} has {} labels but the mesh has {n} faces: give one label per face",
                l.len()
            )));
        }
    }
    Ok(())
}

/// Renumbers labels densely (0.. in increasing label value); returns the ids and their count.
fn dense(labels: &[u32]) -> Result<(Vec<u32>, usize)> {
    let mut values = labels.to_vec();
    values.sort_unstable();
    values.dedup();
    let mut ids = try_vec(labels.len(), 0u32, "label ids")?;
    for (id, l) in ids.iter_mut().zip(labels) {
        *id = values.partition_point(|v| v < l) as u32;
    }
    Ok((ids, values.len()))
}

/// One cell of the sparse contingency table: labels (i, j), face count, area.
struct Cell {
    i: u32,
    j: u32,
    count: f64,
    area: f64,
}

/// Computes every measure (see the module documentation).
pub fn compare(mesh: &Mesh, a: &[u32], b: &[u32]) -> Result<Quality> {
    validate_labels(mesh, a, b)?;
    let n = mesh.triangles.len();
    let (ia, na) = dense(a)?;
    let (ib, nb) = dense(b)?;
    // Coordinates near the ends of the double range (1e300, 1e-310) overflow or underflow the
    // areas, distances and the radius (inf / inf was NaN: found by the fuzz loop). All are
    // measured on the mesh scaled by a power of two, which is exact, so ordinary meshes
    // (scale 1) and scaled ones get the very same measures; the radius is scaled back.
    let scale = power_of_two_scale(mesh);
    let scaled;
    let measured = if scale == 1.0 {
        mesh
    } else {
        scaled = Mesh::new(
            mesh.positions.iter().map(|&p| p * scale).collect(),
            mesh.triangles.clone(),
        )?;
        &scaled
    };
    let raw_area: Vec<f64> = (0..n).map(|t| face_area(measured.corners(t))).collect();
    let total: f64 = raw_area.iter().sum();
    let area: Vec<f64> = if total > 0.0 && total.is_finite() {
        raw_area
    } else {
        vec![1.0; n]
    };
    let total: f64 = area.iter().sum();

    // Sparse contingency table: sort the faces by (label in a, label in b).
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by_key(|&f| (ia[f as usize], ib[f as usize]));
    let mut cells: Vec<Cell> = Vec::new();
    for &f in &order {
        let (i, j, w) = (ia[f as usize], ib[f as usize], area[f as usize]);
        match cells.last_mut() {
            Some(c) if c.i == i && c.j == j => {
                c.count += 1.0;
                c.area += w;
            }
            _ => cells.push(Cell {
                i,
                j,
                count: 1.0,
                area: w,
            }),
        }
    }
    let mut count_a = vec![0.0; na];
    let mut count_b = vec![0.0; nb];
    let mut best_b_in_a = vec![0.0f64; na]; // max_j area(i, j)
    let mut best_a_in_b = vec![0.0f64; nb]; // max_i area(i, j)
    for c in &cells {
        count_a[c.i as usize] += c.count;
        count_b[c.j as usize] += c.count;
        best_b_in_a[c.i as usize] = best_b_in_a[c.i as usize].max(c.area);
        best_a_in_b[c.j as usize] = best_a_in_b[c.j as usize].max(c.area);
    }

    let pairs = |m: f64| m * (m - 1.0) / 2.0;
    let nf = n as f64;
    let rand_index_error = if n < 2 {
        0.0
    } else {
        let s: f64 = count_a.iter().map(|&m| pairs(m)).sum::<f64>()
            + count_b.iter().map(|&m| pairs(m)).sum::<f64>()
            - 2.0 * cells.iter().map(|c| pairs(c.count)).sum::<f64>();
        (s / pairs(nf)).max(0.0)
    };

    // Per segment, its area outside its best match, summed: exactly 0 when the labelings
    // agree (total − Σ best rounds differently from the sum and left 1e-15).
    let mut area_a = vec![0.0f64; na];
    let mut area_b = vec![0.0f64; nb];
    for c in &cells {
        area_a[c.i as usize] += c.area;
        area_b[c.j as usize] += c.area;
    }
    let outside = |areas: &[f64], best: &[f64]| -> f64 {
        areas.iter().zip(best).map(|(a, b)| (a - b).max(0.0)).sum()
    };
    let missing_rate = outside(&area_b, &best_a_in_b) / total;
    let false_alarm_rate = outside(&area_a, &best_b_in_a) / total;

    // Σ_f E(a, b, f) = Σ_ij n_ij (1 − n_ij / a_i).
    let (mut e_ab, mut e_ba, mut e_min) = (0.0, 0.0, 0.0);
    for c in &cells {
        let ab = 1.0 - c.count / count_a[c.i as usize];
        let ba = 1.0 - c.count / count_b[c.j as usize];
        e_ab += c.count * ab;
        e_ba += c.count * ba;
        e_min += c.count * ab.min(ba);
    }

    let cuts_a = cut_vertices(mesh, &ia)?;
    let cuts_b = cut_vertices(mesh, &ib)?;
    let scaled_radius = average_radius(measured);
    let radius = scaled_radius / scale;
    let cut_discrepancy = if cuts_a.is_empty() && cuts_b.is_empty() {
        0.0
    } else {
        let to_b = distances_from(measured, &cuts_b)?;
        let to_a = distances_from(measured, &cuts_a)?;
        let sum: f64 = cuts_a.iter().map(|&v| to_b[v as usize]).sum::<f64>()
            + cuts_b.iter().map(|&v| to_a[v as usize]).sum::<f64>();
        let mean = sum / (cuts_a.len() + cuts_b.len()) as f64;
        if mean == 0.0 {
            0.0
        } else {
            mean / scaled_radius
        }
    };

    Ok(Quality {
        rand_index_error,
        hamming_distance: 0.5 * (missing_rate + false_alarm_rate),
        missing_rate,
        false_alarm_rate,
        gce: e_ab.min(e_ba) / nf,
        lce: e_min / nf,
        cut_discrepancy,
        n_segments_a: na,
        n_segments_b: nb,
        n_cut_vertices_a: cuts_a.len(),
        n_cut_vertices_b: cuts_b.len(),
        average_radius: radius,
    })
}

/// 1, or the power of two that brings the largest coordinate magnitude near 1 when it lies
/// outside [2^-500, 2^500] (far from overflow and underflow either way).
fn power_of_two_scale(mesh: &Mesh) -> f64 {
    let largest = mesh
        .positions
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    if largest == 0.0 || (2f64.powi(-500)..=2f64.powi(500)).contains(&largest) {
        return 1.0;
    }
    let e = largest.log2().floor() as i32;
    2f64.powi((-e).clamp(-1000, 1000))
}

fn face_area(p: [DVec3; 3]) -> f64 {
    0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length()
}

/// Endpoints of the edges whose incident faces carry more than one label, ascending.
pub fn cut_vertices(mesh: &Mesh, labels: &[u32]) -> Result<Vec<u32>> {
    let inc = edge_incidences(&mesh.triangles)?;
    let mut on_cut = try_vec(mesh.n_vertices(), false, "cut flags")?;
    let mut start = 0;
    while start < inc.len() {
        let (a, b, f0) = inc[start];
        let mut end = start + 1;
        let mut cut = false;
        while end < inc.len() && inc[end].0 == a && inc[end].1 == b {
            cut |= labels[inc[end].2 as usize] != labels[f0 as usize];
            end += 1;
        }
        if cut {
            on_cut[a as usize] = true;
            on_cut[b as usize] = true;
        }
        start = end;
    }
    Ok((0..mesh.n_vertices() as u32)
        .filter(|&v| on_cut[v as usize])
        .collect())
}

/// The benchmark's average radius: the area-weighted mean distance from the face centroids to
/// the area-weighted centroid of the surface (vertex mean when the mesh has no area).
pub fn average_radius(mesh: &Mesh) -> f64 {
    let mut centroid = DVec3::ZERO;
    let mut total = 0.0;
    let faces: Vec<(DVec3, f64)> = (0..mesh.triangles.len())
        .map(|t| {
            let p = mesh.corners(t);
            ((p[0] + p[1] + p[2]) / 3.0, face_area(p))
        })
        .collect();
    for &(c, w) in &faces {
        centroid += w * c;
        total += w;
    }
    if !(total > 0.0 && total.is_finite()) {
        let n = faces.len() as f64;
        let c = faces.iter().map(|f| f.0).sum::<DVec3>() / n;
        return faces.iter().map(|f| f.0.distance(c)).sum::<f64>() / n;
    }
    centroid /= total;
    faces
        .iter()
        .map(|&(c, w)| w * c.distance(centroid))
        .sum::<f64>()
        / total
}

/// Dijkstra along mesh edges from all `sources` at once: the graph-geodesic distance of every
/// vertex to the nearest source (+∞ where none is reachable).
pub fn distances_from(mesh: &Mesh, sources: &[u32]) -> Result<Vec<f64>> {
    let n = mesh.n_vertices();
    let edges = &mesh.topology.edges;
    let mut offsets = try_vec(n + 1, 0usize, "adjacency offsets")?;
    for e in edges {
        offsets[e[0] as usize + 1] += 1;
        offsets[e[1] as usize + 1] += 1;
    }
    for v in 0..n {
        offsets[v + 1] += offsets[v];
    }
    let mut fill = offsets.clone();
    let mut neighbours = try_vec(2 * edges.len(), (0u32, 0.0f64), "adjacency")?;
    for e in edges {
        let len = mesh.positions[e[0] as usize].distance(mesh.positions[e[1] as usize]);
        for (x, y) in [(e[0], e[1]), (e[1], e[0])] {
            neighbours[fill[x as usize]] = (y, len);
            fill[x as usize] += 1;
        }
    }
    let mut dist = try_vec(n, f64::INFINITY, "distances")?;
    let mut heap = BinaryHeap::new();
    for &s in sources {
        dist[s as usize] = 0.0;
        heap.push(Reverse((Key(0.0), s)));
    }
    while let Some(Reverse((Key(d), v))) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        for &(w, len) in &neighbours[offsets[v as usize]..offsets[v as usize + 1]] {
            let nd = d + len;
            if nd < dist[w as usize] {
                dist[w as usize] = nd;
                heap.push(Reverse((Key(nd), w)));
            }
        }
    }
    Ok(dist)
}

/// An f64 ordered by `total_cmp`, for the heap.
#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The fraction of elements labelled alike by `a` and `b` after the best one-to-one matching
/// of their label ids: pairs are matched greedily, largest overlap first (exact for the
/// near-diagonal overlap tables of two segmentations of one shape). Elements that either side
/// leaves unlabelled (`NO_LABEL`) count as disagreeing; 1 for two empty labelings. The measure
/// the GCF benchmark and tests quote for "landmark labels as exact ones".
pub fn matched_agreement(a: &[u32], b: &[u32]) -> f64 {
    assert_eq!(a.len(), b.len(), "labelings of different lengths");
    if a.is_empty() {
        return 1.0;
    }
    let compact = |labels: &[u32]| {
        let mut ids: Vec<u32> = labels.iter().copied().filter(|&l| l != NO_LABEL).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    };
    let (ids_a, ids_b) = (compact(a), compact(b));
    let mut overlap = vec![0usize; ids_a.len() * ids_b.len()];
    for (&x, &y) in a.iter().zip(b) {
        if let (Ok(i), Ok(j)) = (ids_a.binary_search(&x), ids_b.binary_search(&y)) {
            overlap[i * ids_b.len() + j] += 1;
        }
    }
    let mut cells: Vec<(usize, usize, usize)> = overlap
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(k, &c)| (c, k / ids_b.len(), k % ids_b.len()))
        .collect();
    // Largest overlap first; ties by the lower ids, so the result is deterministic.
    cells.sort_unstable_by(|p, q| q.0.cmp(&p.0).then((p.1, p.2).cmp(&(q.1, q.2))));
    let (mut used_a, mut used_b) = (vec![false; ids_a.len()], vec![false; ids_b.len()]);
    let mut agree = 0;
    for (c, i, j) in cells {
        if !used_a[i] && !used_b[j] {
            used_a[i] = true;
            used_b[j] = true;
            agree += c;
        }
    }
    agree as f64 / a.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A w × h grid of unit squares in the z = 0 plane, two triangles per square; the faces of
    /// square (x, y) are 2 (y w + x) and 2 (y w + x) + 1.
    fn grid(w: usize, h: usize) -> Mesh {
        let mut p = Vec::new();
        for y in 0..=h {
            for x in 0..=w {
                p.push(DVec3::new(x as f64, y as f64, 0.0));
            }
        }
        let id = |x: usize, y: usize| (y * (w + 1) + x) as u32;
        let mut t = Vec::new();
        for y in 0..h {
            for x in 0..w {
                t.push([id(x, y), id(x + 1, y), id(x + 1, y + 1)]);
                t.push([id(x, y), id(x + 1, y + 1), id(x, y + 1)]);
            }
        }
        Mesh::new(p, t).unwrap()
    }

    /// Labels of a grid's faces by the column of their square.
    fn by_column(w: usize, h: usize, label: impl Fn(usize) -> u32) -> Vec<u32> {
        let mut l = Vec::new();
        for _ in 0..h {
            for x in 0..w {
                l.push(label(x));
                l.push(label(x));
            }
        }
        l
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} != {b}");
    }

    #[test]
    fn identical_labelings_score_zero() {
        let m = grid(4, 2);
        let l = by_column(4, 2, |x| (x / 2) as u32);
        let q = compare(&m, &l, &l).unwrap();
        for v in [
            q.rand_index_error,
            q.hamming_distance,
            q.missing_rate,
            q.false_alarm_rate,
            q.gce,
            q.lce,
            q.cut_discrepancy,
        ] {
            assert_eq!(v, 0.0);
        }
        assert_eq!((q.n_segments_a, q.n_segments_b), (2, 2));
        // The cut is the line x = 2: 3 vertices on each side.
        assert_eq!((q.n_cut_vertices_a, q.n_cut_vertices_b), (3, 3));
    }

    /// A 4 × 1 grid (8 faces of area 1/2) split at x = 2 in `a` (4 + 4 faces) and not at all in
    /// `b`: by hand, 1 − RI = (2 C(4,2) + C(8,2) − 2 · 2 C(4,2)) / C(8,2) = 16/28; Rm = (4 − 2)
    /// / 4 = 1/2 (b's one segment is half outside its best match), Rf = 0 (each part of a lies
    /// inside its best match); GCE = LCE = 0 (a refines b).
    #[test]
    fn a_split_against_no_split() {
        let m = grid(4, 1);
        let a = by_column(4, 1, |x| (x >= 2) as u32);
        let b = vec![7; 8];
        let q = compare(&m, &a, &b).unwrap();
        close(q.rand_index_error, 16.0 / 28.0);
        close(q.missing_rate, 0.5);
        close(q.false_alarm_rate, 0.0);
        close(q.hamming_distance, 0.25);
        close(q.gce, 0.0);
        close(q.lce, 0.0);
        assert!(q.cut_discrepancy.is_infinite());
        // Swapping the roles swaps Rm and Rf.
        let r = compare(&m, &b, &a).unwrap();
        close(r.missing_rate, 0.0);
        close(r.false_alarm_rate, 0.5);
    }

    /// Two splits of a 4 × 1 grid (8 faces of area 1/2), at x = 1 (a: 2 | 6 faces) and x = 2
    /// (b: 4 | 4): contingency [[2, 0], [2, 4]]. 1 − RI = (C(2,2) + C(6,2) + 2 C(4,2)
    /// − 2 (C(2,2) + C(2,2) + C(4,2))) / C(8,2) = (1 + 15 + 12 − 16) / 28 = 12/28. GCE: Σ_f
    /// E(a,b,f) = 2 · (1 − 2/6) + 4 · (1 − 4/6) = 8/3 (a's second part), Σ_f E(b,a,f) =
    /// 4 · (1 − 2/4) = 2 (b's first part; b's second lies inside a's second), so GCE = 2/8.
    #[test]
    fn two_different_splits_by_hand() {
        let m = grid(4, 1);
        let a = by_column(4, 1, |x| (x >= 1) as u32);
        let b = by_column(4, 1, |x| (x >= 2) as u32);
        let q = compare(&m, &a, &b).unwrap();
        close(q.rand_index_error, 12.0 / 28.0);
        // Total area 4. DH(a ⇒ b): b's parts (area 2 each) best matched by a's second part
        // (overlaps 1 and 2): leftovers 1 + 0 → Rm = 1/4. DH(b ⇒ a): a's parts (1, 3) best
        // matched by b's first (1) and second (2): leftovers 0 + 1 → Rf = 1/4.
        close(q.missing_rate, 0.25);
        close(q.false_alarm_rate, 0.25);
        close(q.hamming_distance, 0.25);
        close(q.gce, 2.0 / 8.0);
        // Per face min(E(a,b), E(b,a)): a0∩b0 (2 faces): min(0, 1/2) = 0; a1∩b0 (2 faces):
        // min(2/3, 1/2) = 1/2; a1∩b1 (4 faces): min(1/3, 0) = 0 → LCE = 1/8.
        close(q.lce, 1.0 / 8.0);
        // Cuts at x = 1 and x = 2, two vertices each, 1 apart; the grid's average radius:
        let r = average_radius(&m);
        close(q.cut_discrepancy, 1.0 / r);
        close(q.average_radius, r);
    }

    #[test]
    fn renaming_labels_changes_nothing() {
        let m = grid(6, 3);
        let a: Vec<u32> = (0..36).map(|f| ((f * 7) % 5) as u32).collect();
        let b = by_column(6, 3, |x| (x / 3) as u32);
        let q = compare(&m, &a, &b).unwrap();
        let perm = |l: u32| [40, 3, u32::MAX, 0, 17][l as usize];
        let a2: Vec<u32> = a.iter().map(|&l| perm(l)).collect();
        let b2: Vec<u32> = b.iter().map(|&l| 1000 - l).collect();
        assert_eq!(compare(&m, &a2, &b2).unwrap(), q);
        // Symmetric measures stay when the sides swap; Rm and Rf trade places.
        let r = compare(&m, &b, &a).unwrap();
        close(r.rand_index_error, q.rand_index_error);
        close(r.gce, q.gce);
        close(r.lce, q.lce);
        close(r.cut_discrepancy, q.cut_discrepancy);
        close(r.missing_rate, q.false_alarm_rate);
        assert!(q.rand_index_error > 0.0 && q.gce > 0.0 && q.cut_discrepancy > 0.0);
    }

    #[test]
    fn average_radius_of_a_square() {
        // Unit square centred at (0.5, 0.5): face centroids at distance sqrt(2)/6 · ... — by
        // symmetry both triangles' centroids are sqrt((1/6)^2 + (1/6)^2) from the centre.
        let m = grid(1, 1);
        close(average_radius(&m), (2.0f64).sqrt() / 6.0);
    }

    #[test]
    fn rejected_lengths_name_the_labeling() {
        let m = grid(2, 1);
        let e = compare(&m, &[0; 4], &[0; 3]).unwrap_err();
        assert_eq!(e.kind, crate::ErrorKind::InvalidArgument);
        assert!(e.message.contains("labels_b has 3 labels"), "{}", e.message);
    }

    #[test]
    fn matched_agreement_pairs_labels_by_overlap() {
        // Renamed labels agree fully; one element moved: 5 of 6.
        assert_eq!(
            matched_agreement(&[0, 0, 1, 1, 2, 2], &[7, 7, 3, 3, 5, 5]),
            1.0
        );
        assert!(
            (matched_agreement(&[0, 0, 1, 1, 2, 2], &[7, 7, 3, 3, 3, 5]) - 5.0 / 6.0).abs() < 1e-12
        );
        // Two labels merged into one: the larger part is matched, the smaller disagrees.
        assert!(
            (matched_agreement(&[0, 0, 0, 1, 1, 2], &[4, 4, 4, 4, 4, 9]) - 4.0 / 6.0).abs() < 1e-12
        );
        // Unlabelled elements disagree.
        assert!((matched_agreement(&[0, NO_LABEL], &[0, NO_LABEL]) - 0.5).abs() < 1e-12);
        assert_eq!(matched_agreement(&[], &[]), 1.0);
    }
}
