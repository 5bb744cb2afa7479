//! Cuts moved onto the nearby path of least cost along concave edges: the minima rule
//! (people cut along concave creases) applied to the boundaries a clustering drew, as Katz and
//! Tal's fuzzy decomposition (2003) finishes its cuts.
//!
//! For each pair of adjacent segments (a, b), the faces of a and b within a band around their
//! common boundary are set free; the faces of a (and of b) just outside the band stay and
//! anchor the cut. The free faces are relabelled a or b by the minimum cut between the two
//! anchors in the faces' dual graph, where crossing the edge between faces f and g costs its
//! length times Katz and Tal's 1 / (1 + d(f, g) / mean d) with the angular distance
//! d = η (1 − cos α) on a convex edge and 1 − cos α on a concave one (α: the angle between the
//! normals, each smoothed over the faces around its corners): a cut along a concave crease
//! costs a fraction of one across a flat or bulging region of the same length. Only the band
//! moves; its half width is a fraction `band` of the radius of a disc with the smaller part's
//! area (the scale of the part, not of the mesh's sampling), and `PASSES` rounds, each centred
//! on the cuts the last left, bound how far a boundary can travel. Pairs are refined in order
//! of their label pair, each on the labels the previous ones left, so the result depends on
//! the mesh and the labels alone.
//!
//! Why one file: the band, the dual graph and its minimum cut serve only this step; the tests
//! at its end build the folded meshes they cut (the code itself is under 600 lines).

use crate::error::{Result, try_vec};
use crate::geometry::mesh::{Mesh, NO_LABEL, edge_incidences, power_of_two_below};
use crate::segmentation::concave_merge::interior_edges;
use glam::DVec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Parameters of [`refine_boundaries`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineParams {
    /// Half width of the free band, as a fraction of √(area of the smaller part / π).
    pub band: f64,
    /// Katz and Tal's η: how much less a convex edge's angle counts than a concave one's.
    pub convex_weight: f64,
}

impl Default for RefineParams {
    fn default() -> Self {
        RefineParams {
            band: 0.5,
            // Katz and Tal take 0.1–0.2; but a convex edge is never where people cut (the
            // minima rule), and with any weight the convex edges along a tube are cheaper to
            // cut than its flat rings, so a cut across a limb would zigzag along it.
            convex_weight: 0.0,
        }
    }
}

/// The tie-break that keeps a face's label (see `refine_pair`): moving a cut across a strip of
/// faces must save a ten-thousandth of the strip's length, far below what a concave edge
/// saves (a crease of 90° costs a few hundredths of a flat edge of its length).
const KEEP_WEIGHT: f64 = 1e-4;

/// Rounds of refinement: each centres the bands on the cuts the last round left, so that a
/// cut whose crease lies beyond one band's reach gets there in steps instead of stopping at
/// the band's ragged edge.
const PASSES: usize = 4;

/// The least mean angular distance: 1 − cos 5°. A surface whose edges bend less on average is
/// taken as flat (its cut costs are lengths), so that rounding in the normals of a plane
/// does not become a crease.
const FLAT_ANGULAR: f64 = 0.003_805_301_9;

/// A dual edge: faces f and g share an edge whose crossing costs `cost`.
#[derive(Clone, Copy)]
struct DualEdge {
    f: u32,
    g: u32,
    cost: f64,
    /// Distance between the faces' centroids (the band's distances run over these).
    hop: f64,
}

/// Relabels faces near each boundary so that the cut follows concave creases (module doc).
/// `face_labels` holds labels `0..count` (or `NO_LABEL`); returns how many faces changed.
pub fn refine_boundaries(
    mesh: &Mesh,
    face_labels: &mut [u32],
    count: usize,
    params: &RefineParams,
) -> Result<usize> {
    let scaled = on_own_scale(mesh)?;
    let mesh = &scaled;
    let edges = dual_edges(mesh, params.convex_weight)?;
    let mut adjacency: Vec<Vec<u32>> = vec![Vec::new(); mesh.triangles.len()];
    for (i, e) in edges.iter().enumerate() {
        adjacency[e.f as usize].push(i as u32);
        adjacency[e.g as usize].push(i as u32);
    }
    let area: Vec<f64> = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            0.5 * (b - a).cross(c - a).length()
        })
        .collect();
    let before = face_labels.to_vec();
    let mut part_area = vec![0.0f64; count];
    for (&l, &s) in face_labels.iter().zip(&area) {
        if (l as usize) < count {
            part_area[l as usize] += s;
        }
    }
    for _ in 0..PASSES {
        let mut moved = 0;
        for (a, b) in adjacent_pairs(&edges, face_labels, count) {
            let smaller = part_area[a as usize].min(part_area[b as usize]);
            let radius = params.band * (smaller / std::f64::consts::PI).sqrt();
            let changed = refine_pair(&edges, &adjacency, &area, face_labels, (a, b), radius)?;
            for &f in &changed {
                // A changed face went from one label of the pair to the other.
                let (to, from) = if face_labels[f as usize] == a {
                    (a, b)
                } else {
                    (b, a)
                };
                part_area[to as usize] += area[f as usize];
                part_area[from as usize] -= area[f as usize];
            }
            moved += changed.len();
        }
        if moved == 0 {
            break;
        }
    }
    Ok(before
        .iter()
        .zip(face_labels.iter())
        .filter(|(x, y)| x != y)
        .count())
}

/// The mesh divided by the power of two at most its largest coordinate (exact). Every cost and
/// the band are ratios of lengths, areas and angles, so they are the same at any scale, and on
/// this copy nothing overflows (coordinates of 1e300) or underflows (1e-300).
pub(crate) fn on_own_scale(mesh: &Mesh) -> Result<Mesh> {
    let largest = mesh
        .positions
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let s = power_of_two_below(largest);
    let mut positions = try_vec(mesh.positions.len(), DVec3::ZERO, "scaled positions")?;
    for (q, p) in positions.iter_mut().zip(&mesh.positions) {
        *q = if s > 0.0 { *p / s } else { *p };
    }
    Ok(Mesh {
        positions,
        triangles: mesh.triangles.clone(),
        topology: mesh.topology.clone(),
    })
}

/// The dual graph's edges with Katz and Tal's costs (module doc).
fn dual_edges(mesh: &Mesh, convex_weight: f64) -> Result<Vec<DualEdge>> {
    let crossings = crossings(mesh, convex_weight)?;
    Ok(crossings
        .edges
        .iter()
        .map(|c| DualEdge {
            f: c.f,
            g: c.g,
            cost: c.length / (1.0 + c.angular / crossings.mean_angular),
            hop: c.hop,
        })
        .collect())
}

/// One interior edge seen from the faces it separates.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    /// The edge's end vertices.
    pub u: u32,
    pub v: u32,
    /// The faces on either side.
    pub f: u32,
    pub g: u32,
    /// The edge's length.
    pub length: f64,
    /// Katz and Tal's angular distance across it (module doc): 1 − cos α on a concave edge,
    /// η (1 − cos α) on a convex one.
    pub angular: f64,
    /// Distance between the faces' centroids.
    pub hop: f64,
}

/// The interior edges' crossings and their mean angular distance (at least `FLAT_ANGULAR`).
pub struct Crossings {
    pub edges: Vec<Crossing>,
    pub mean_angular: f64,
}

/// Every interior edge's crossing (module doc). The angle across an edge is that between the
/// two faces' normals smoothed over their corners' faces (`smoothed_normals`), so that the
/// alternating creases of a faceted surface (a tube whose quads are not planar) do not read as
/// valleys a cut could zigzag along; a crease between parts spans more than a triangle and
/// survives the smoothing. Lengths are on the mesh's own scale (`on_own_scale`); only their
/// ratios mean anything.
pub fn crossings(mesh: &Mesh, convex_weight: f64) -> Result<Crossings> {
    let centroid = |t: usize| {
        let [a, b, c] = mesh.corners(t);
        (a + b + c) / 3.0
    };
    let interior = interior_edges(mesh)?;
    let outward = outward_signs(mesh)?;
    let normal = smoothed_normals(mesh)?;
    let none = Crossing {
        u: 0,
        v: 0,
        f: 0,
        g: 0,
        length: 0.0,
        angular: 0.0,
        hop: 0.0,
    };
    let mut edges = try_vec(interior.len(), none, "dual edges")?;
    for (c, &(u, v, f, g)) in edges.iter_mut().zip(&interior) {
        let (nf, ng) = (normal[f], normal[g]);
        let length = mesh.positions[u as usize].distance(mesh.positions[v as usize]);
        let angular = if nf == DVec3::ZERO || ng == DVec3::ZERO {
            0.0
        } else {
            // A valley: the normals turn towards each other along the step from f to g.
            let bend = (ng - nf).dot(centroid(g) - centroid(f));
            let sign = outward[mesh.topology.vertex_component[u as usize] as usize];
            let d = 1.0 - nf.dot(ng).clamp(-1.0, 1.0);
            if bend * sign < 0.0 {
                d
            } else {
                convex_weight * d
            }
        };
        *c = Crossing {
            u,
            v,
            f: f as u32,
            g: g as u32,
            length,
            angular,
            hop: centroid(f).distance(centroid(g)),
        };
    }
    let mean = edges.iter().map(|c| c.angular).sum::<f64>() / edges.len().max(1) as f64;
    Ok(Crossings {
        edges,
        mean_angular: mean.max(FLAT_ANGULAR),
    })
}

/// Each face's normal averaged with those of the faces around its corners (area-weighted
/// vertex normals, their mean over the face's corners); zero for a face with no area around.
fn smoothed_normals(mesh: &Mesh) -> Result<Vec<DVec3>> {
    let mut at_vertex = try_vec(mesh.n_vertices(), DVec3::ZERO, "vertex normals")?;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = mesh.corners(t);
        let n = (b - a).cross(c - a);
        for &v in tri {
            at_vertex[v as usize] += n;
        }
    }
    let mut out = try_vec(mesh.triangles.len(), DVec3::ZERO, "face normals")?;
    for (o, tri) in out.iter_mut().zip(&mesh.triangles) {
        let sum: DVec3 = tri
            .iter()
            .map(|&v| at_vertex[v as usize].normalize_or_zero())
            .sum();
        *o = sum.normalize_or_zero();
    }
    Ok(out)
}

/// Per component, +1 when its faces' normals point out of the volume it encloses (its signed
/// volume is positive) and −1 when they point in, so that a valley reads as concave on a closed
/// mesh wound either way; +1 for a component with a border (its signed volume depends on where
/// the origin is), whose outside is taken as its normals' side.
fn outward_signs(mesh: &Mesh) -> Result<Vec<f64>> {
    let n = mesh.topology.n_components;
    let component = |t: usize| mesh.topology.vertex_component[mesh.triangles[t][0] as usize];
    let mut volume = vec![0.0f64; n];
    for t in 0..mesh.triangles.len() {
        let c = component(t);
        if c != NO_LABEL {
            let [a, b, d] = mesh.corners(t);
            volume[c as usize] += a.dot(b.cross(d));
        }
    }
    let mut open = vec![false; n];
    let inc = edge_incidences(&mesh.triangles)?;
    let mut i = 0;
    while i < inc.len() {
        let mut j = i + 1;
        while j < inc.len() && (inc[j].0, inc[j].1) == (inc[i].0, inc[i].1) {
            j += 1;
        }
        let c = component(inc[i].2 as usize);
        if j - i == 1 && c != NO_LABEL {
            open[c as usize] = true;
        }
        i = j;
    }
    Ok(volume
        .iter()
        .zip(&open)
        .map(|(&v, &o)| if v < 0.0 && !o { -1.0 } else { 1.0 })
        .collect())
}

/// The label pairs (a < b) that share a boundary, in increasing order.
fn adjacent_pairs(edges: &[DualEdge], labels: &[u32], count: usize) -> Vec<(u32, u32)> {
    let mut pairs: Vec<(u32, u32)> = edges
        .iter()
        .map(|e| (labels[e.f as usize], labels[e.g as usize]))
        .filter(|&(x, y)| x != y && x != NO_LABEL && y != NO_LABEL)
        .filter(|&(x, y)| (x as usize) < count && (y as usize) < count)
        .map(|(x, y)| (x.min(y), x.max(y)))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// One pair's band of half width `radius` and its minimum cut (module doc); returns the faces
/// relabelled.
fn refine_pair(
    edges: &[DualEdge],
    adjacency: &[Vec<u32>],
    area: &[f64],
    labels: &mut [u32],
    (a, b): (u32, u32),
    radius: f64,
) -> Result<Vec<u32>> {
    let free = band_faces(edges, adjacency, labels, (a, b), radius);
    if free.is_empty() {
        return Ok(vec![]);
    }
    let mut node = try_vec(labels.len(), u32::MAX, "band nodes")?;
    for (i, &f) in free.iter().enumerate() {
        node[f as usize] = i as u32 + 2;
    }
    // Node 0: the anchor of a (source), 1: that of b (sink), 2..: the free faces.
    let mut graph = FlowGraph::new(free.len() + 2);
    let (mut anchored_a, mut anchored_b) = (false, false);
    for e in edges {
        let (nf, ng) = (node[e.f as usize], node[e.g as usize]);
        match (nf != u32::MAX, ng != u32::MAX) {
            (true, true) => graph.add_edge(nf, ng, e.cost),
            (true, false) | (false, true) => {
                let (inside, outside) = if nf != u32::MAX { (nf, e.g) } else { (ng, e.f) };
                let l = labels[outside as usize];
                if l == a {
                    graph.add_edge(0, inside, e.cost);
                    anchored_a = true;
                } else if l == b {
                    graph.add_edge(1, inside, e.cost);
                    anchored_b = true;
                }
            }
            (false, false) => {}
        }
    }
    if !(anchored_a && anchored_b) {
        // The band covers a whole part: nothing anchors one side of the cut.
        return Ok(vec![]);
    }
    // Each free face keeps its label unless moving it saves more than KEEP_WEIGHT times its
    // area over the mean edge length: cuts of equal cost (a flat region) do not drift.
    let mean_edge = edges.iter().map(|e| e.hop).sum::<f64>() / edges.len().max(1) as f64;
    for (i, &f) in free.iter().enumerate() {
        let terminal = if labels[f as usize] == a { 0 } else { 1 };
        let keep = KEEP_WEIGHT * area[f as usize] / mean_edge.max(f64::MIN_POSITIVE);
        graph.add_edge(terminal, i as u32 + 2, keep);
    }
    let source_side = graph.min_cut_source_side(0, 1);
    let mut changed = vec![];
    for (i, &f) in free.iter().enumerate() {
        let l = if source_side[i + 2] { a } else { b };
        if labels[f as usize] != l {
            labels[f as usize] = l;
            changed.push(f);
        }
    }
    Ok(changed)
}

/// The faces of a and b less than `radius` (centroid to centroid, over faces of the pair) from
/// a face of the pair that touches the other label, in increasing order.
fn band_faces(
    edges: &[DualEdge],
    adjacency: &[Vec<u32>],
    labels: &[u32],
    (a, b): (u32, u32),
    radius: f64,
) -> Vec<u32> {
    // Distances of the faces reached so far; the band is small, so a map, not a mesh-sized array.
    let mut dist: std::collections::HashMap<u32, f64, foldhash::fast::FixedState> =
        Default::default();
    let mut heap = BinaryHeap::new();
    for e in edges {
        let (lf, lg) = (labels[e.f as usize], labels[e.g as usize]);
        if (lf, lg) == (a, b) || (lf, lg) == (b, a) {
            for f in [e.f, e.g] {
                if dist.insert(f, 0.0).is_none() {
                    heap.push(Visit(0.0, f));
                }
            }
        }
    }
    while let Some(Visit(d, f)) = heap.pop() {
        if d > dist[&f] {
            continue;
        }
        for &i in &adjacency[f as usize] {
            let e = &edges[i as usize];
            let g = if e.f == f { e.g } else { e.f };
            let l = labels[g as usize];
            let nd = d + e.hop;
            if (l != a && l != b) || nd >= radius {
                continue;
            }
            if dist.get(&g).is_none_or(|&old| nd < old) {
                dist.insert(g, nd);
                heap.push(Visit(nd, g));
            }
        }
    }
    let mut band: Vec<u32> = dist.into_keys().filter(|_| radius > 0.0).collect();
    band.sort_unstable();
    band
}

/// A Dijkstra entry: the smallest distance first, then the smallest face.
#[derive(PartialEq)]
struct Visit(f64, u32);

impl Eq for Visit {}

impl Ord for Visit {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}

impl PartialOrd for Visit {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// An undirected capacitated graph for Dinic's maximum flow.
struct FlowGraph {
    head: Vec<u32>,
    /// Arc i goes to `to[i]` with residual `cap[i]`; arcs 2j and 2j + 1 are each other's
    /// reverse; `next[i]` chains a node's arcs.
    to: Vec<u32>,
    cap: Vec<f64>,
    next: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl FlowGraph {
    fn new(n: usize) -> Self {
        FlowGraph {
            head: vec![NONE; n],
            to: Vec::new(),
            cap: Vec::new(),
            next: Vec::new(),
        }
    }

    /// An undirected edge: capacity c both ways.
    fn add_edge(&mut self, u: u32, v: u32, c: f64) {
        for (x, y) in [(u, v), (v, u)] {
            self.to.push(y);
            self.cap.push(c);
            self.next.push(self.head[x as usize]);
            self.head[x as usize] = self.to.len() as u32 - 1;
        }
    }

    /// The nodes on the source's side of a minimum s–t cut (Dinic's algorithm; capacities
    /// below a relative epsilon count as saturated, so that rounding ends the search).
    fn min_cut_source_side(&mut self, s: u32, t: u32) -> Vec<bool> {
        let eps = 1e-12 * self.cap.iter().cloned().fold(0.0, f64::max);
        let n = self.head.len();
        let mut level = vec![u32::MAX; n];
        let mut cursor = vec![NONE; n];
        loop {
            if !self.levels(s, eps, &mut level) || level[t as usize] == u32::MAX {
                break;
            }
            cursor.copy_from_slice(&self.head);
            while self.augment(s, t, f64::INFINITY, eps, &level, &mut cursor) > eps {}
        }
        level.iter().map(|&l| l != u32::MAX).collect()
    }

    /// Breadth-first levels from s over arcs with residual capacity; false if none.
    fn levels(&self, s: u32, eps: f64, level: &mut [u32]) -> bool {
        level.fill(u32::MAX);
        level[s as usize] = 0;
        let mut queue = std::collections::VecDeque::from([s]);
        while let Some(u) = queue.pop_front() {
            let mut i = self.head[u as usize];
            while i != NONE {
                let v = self.to[i as usize];
                if self.cap[i as usize] > eps && level[v as usize] == u32::MAX {
                    level[v as usize] = level[u as usize] + 1;
                    queue.push_back(v);
                }
                i = self.next[i as usize];
            }
        }
        true
    }

    /// One augmenting path in the level graph (iterative depth-first search); its flow.
    fn augment(
        &mut self,
        s: u32,
        t: u32,
        limit: f64,
        eps: f64,
        level: &[u32],
        cursor: &mut [u32],
    ) -> f64 {
        let mut path: Vec<u32> = Vec::new(); // arcs from s
        let mut u = s;
        loop {
            if u == t {
                let pushed = path
                    .iter()
                    .map(|&i| self.cap[i as usize])
                    .fold(limit, f64::min);
                for &i in &path {
                    self.cap[i as usize] -= pushed;
                    self.cap[(i ^ 1) as usize] += pushed;
                }
                return pushed;
            }
            let mut advanced = false;
            while cursor[u as usize] != NONE {
                let i = cursor[u as usize];
                let v = self.to[i as usize];
                if self.cap[i as usize] > eps && level[v as usize] == level[u as usize] + 1 {
                    path.push(i);
                    u = v;
                    advanced = true;
                    break;
                }
                cursor[u as usize] = self.next[i as usize];
            }
            if !advanced {
                // A dead end: retreat and skip the arc that led here.
                let Some(i) = path.pop() else {
                    return 0.0;
                };
                u = self.to[(i ^ 1) as usize];
                cursor[u as usize] = self.next[i as usize];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of 2 × n × n triangles over [0, 1]², folded into a valley along x = `crease`:
    /// z = depth · |x − crease|.
    fn valley(n: usize, crease: f64, depth: f64) -> Mesh {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
                positions.push(DVec3::new(x, y, depth * (x - crease).abs()));
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(positions, triangles).unwrap()
    }

    fn face_x(mesh: &Mesh, t: usize) -> f64 {
        mesh.corners(t).iter().map(|p| p.x).sum::<f64>() / 3.0
    }

    /// A cut drawn a little off a concave crease moves onto it.
    #[test]
    fn a_cut_near_a_valley_moves_onto_it() {
        let mesh = valley(40, 0.5, 1.0);
        let mut labels: Vec<u32> = (0..mesh.triangles.len())
            .map(|t| (face_x(&mesh, t) > 0.6) as u32)
            .collect();
        let changed = refine_boundaries(&mesh, &mut labels, 2, &RefineParams::default()).unwrap();
        assert!(changed > 0);
        for (t, &l) in labels.iter().enumerate() {
            assert_eq!(l, (face_x(&mesh, t) > 0.5) as u32, "face {t}");
        }
    }

    /// On a flat sheet nothing is concave: the cut becomes the shortest path in its band, a
    /// zigzag straightens and a straight cut stays.
    #[test]
    fn on_a_flat_sheet_a_zigzag_straightens_and_a_straight_cut_stays() {
        let mesh = valley(40, 0.5, 0.0);
        let straight: Vec<u32> = (0..mesh.triangles.len())
            .map(|t| (face_x(&mesh, t) > 0.5) as u32)
            .collect();
        let mut labels = straight.clone();
        let changed = refine_boundaries(&mesh, &mut labels, 2, &RefineParams::default()).unwrap();
        assert_eq!(changed, 0);
        assert_eq!(labels, straight);
        // A zigzag of 2 columns around x = 0.5, period 4 rows.
        let zigzag: Vec<u32> = (0..mesh.triangles.len())
            .map(|t| {
                let y = mesh.corners(t).iter().map(|p| p.y).sum::<f64>() / 3.0;
                let shift = if ((y * 10.0) as usize).is_multiple_of(2) {
                    0.05
                } else {
                    -0.05
                };
                (face_x(&mesh, t) > 0.5 + shift) as u32
            })
            .collect();
        let cut_length = |l: &[u32]| {
            dual_edges(&mesh, 0.2)
                .unwrap()
                .iter()
                .filter(|e| l[e.f as usize] != l[e.g as usize])
                .map(|e| e.cost)
                .sum::<f64>()
        };
        let mut labels = zigzag.clone();
        refine_boundaries(&mesh, &mut labels, 2, &RefineParams::default()).unwrap();
        assert!(cut_length(&labels) < 0.8 * cut_length(&zigzag));
        let ones = labels.iter().filter(|&&l| l == 1).count();
        assert!(ones > mesh.triangles.len() / 3 && ones < 2 * mesh.triangles.len() / 3);
    }

    /// The result is a function of the mesh and labels, and labels outside the pairs' bands
    /// never change (a third label far away stays whole).
    #[test]
    fn deterministic_and_local() {
        let mesh = valley(30, 0.5, 0.8);
        let labels: Vec<u32> = (0..mesh.triangles.len())
            .map(|t| {
                let x = face_x(&mesh, t);
                if x < 0.15 { 2 } else { (x > 0.57) as u32 }
            })
            .collect();
        let mut one = labels.clone();
        let mut two = labels.clone();
        let p = RefineParams::default();
        refine_boundaries(&mesh, &mut one, 3, &p).unwrap();
        refine_boundaries(&mesh, &mut two, 3, &p).unwrap();
        assert_eq!(one, two);
        for (t, (&before, &after)) in labels.iter().zip(&one).enumerate() {
            if face_x(&mesh, t) < 0.1 || face_x(&mesh, t) > 0.75 {
                assert_eq!(before, after, "face {t} far from the cuts changed");
            }
        }
    }

    /// An open cylinder of `segments` × `rings` vertices, radius 0.15, ring spacing 0.08.
    fn tube(segments: usize, rings: usize) -> Mesh {
        let mut positions = Vec::new();
        for j in 0..rings {
            for i in 0..segments {
                let a = i as f64 / segments as f64 * std::f64::consts::TAU;
                positions.push(DVec3::new(0.15 * a.cos(), 0.15 * a.sin(), 0.08 * j as f64));
            }
        }
        let id = |i: usize, j: usize| (j * segments + i % segments) as u32;
        let mut triangles = Vec::new();
        for j in 0..rings - 1 {
            for i in 0..segments {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(positions, triangles).unwrap()
    }

    /// Around a tube every ring is a cut of the same cost: a ring cut stays where it is.
    #[test]
    fn a_ring_cut_around_a_tube_stays() {
        let mesh = tube(12, 30);
        let ring = |t: usize| (mesh.corners(t).iter().map(|p| p.z).sum::<f64>() / 3.0 > 1.2) as u32;
        let before: Vec<u32> = (0..mesh.triangles.len()).map(ring).collect();
        let mut labels = before.clone();
        refine_boundaries(&mesh, &mut labels, 2, &RefineParams::default()).unwrap();
        assert_eq!(labels, before);
    }

    /// The same cut at any scale: the costs are ratios, computed on the mesh's own scale.
    #[test]
    fn the_scale_does_not_matter() {
        let run = |scale: f64| {
            let mut mesh = valley(30, 0.5, 1.0);
            mesh.positions.iter_mut().for_each(|p| *p *= scale);
            let mut labels: Vec<u32> = (0..mesh.triangles.len())
                .map(|t| (face_x(&mesh, t) > 0.6 * scale) as u32)
                .collect();
            refine_boundaries(&mesh, &mut labels, 2, &RefineParams::default()).unwrap();
            labels
        };
        let one = run(1.0);
        assert!(one.contains(&0) && one.contains(&1));
        for scale in [1e300, 1e-300, 1e-310, 0.1, 3.0] {
            assert_eq!(run(scale), one, "scale {scale}");
        }
    }
}
