//! Isotropic remeshing (Botsch & Kobbelt 2004, the scheme of MeshLab's "Isotropic Explicit
//! Remeshing"): each iteration splits edges longer than 4/3 L at their midpoint, collapses
//! edges shorter than 4/5 L (unless that would make an edge longer than 4/3 L, break the link
//! condition or fold a face), flips edges when that brings the four vertices' valences closer
//! to 6 (4 on the border), moves every free vertex towards the centroid of its neighbours in
//! its tangent plane, and projects it back onto the closest point of the input surface.
//!
//! Features are kept: an input edge is a feature when its faces meet at a dihedral angle
//! above `feature_angle_deg`, or when it has one face (the border) or more than two
//! (non-manifold). A vertex on a feature never moves; feature edges are split (their
//! midpoints become feature vertices, on the input edge) but never collapsed or flipped, and
//! a collapse never moves a feature vertex. So borders, creases and CAD edges survive exactly.
//!
//! Progress: "remesh" before and after, and within each round the stages "remesh-split",
//! "remesh-collapse", "remesh-flip", "remesh-relax" and "remesh-project" (each a fifth of the
//! round), reported at their start and every 4096 edges or vertices, so a cancel
//! takes effect within that much work even in one long round of a large mesh.
//!
//! Also here: [`SurfaceLocator`], the closest point on a triangle mesh through a uniform grid,
//! used for the projection and to carry labels from a remeshed mesh back to the input.
//!
//! Why one long file: the five operations of a round (split, collapse, flip, relax, project)
//! share one edge and feature bookkeeping, and the projection needs the locator.

use crate::error::{Error, Result};
use crate::geometry::mesh::Mesh;
use crate::progress::Progress;
use glam::DVec3;
use std::collections::{HashMap, HashSet};

/// Edge sets and maps hashed with foldhash's fixed-seed hasher: the remesher looks an edge up
/// at every split, collapse and flip, and the standard library's SipHash was a tenth of the
/// proxy's time; nothing iterates them in an order that reaches the output.
pub type EdgeSet = HashSet<(u32, u32), foldhash::fast::FixedState>;

/// Edges or vertices a remeshing step handles between two progress reports: a few
/// milliseconds of work (a closest-point projection is the slowest, microseconds each), so
/// cancelling is prompt while the callback costs nothing measurable.
const REPORT_EVERY: usize = 4096;

/// Reports `done / total` of the current step every `REPORT_EVERY` items.
fn tick(progress: &mut Progress, done: usize, total: usize, stage: &str) -> Result<()> {
    if done % REPORT_EVERY == REPORT_EVERY - 1 {
        progress.report(done as f32 / total.max(1) as f32, stage)?;
    }
    Ok(())
}

/// Parameters of [`isotropic_remesh`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RemeshParams {
    /// Target edge length L; 0 chooses [`default_target_edge_length`].
    pub target_edge_length: f64,
    /// Split–collapse–flip–relax–project rounds. Default 10 (as MeshLab's filter).
    pub iterations: usize,
    /// Edges whose faces meet at a dihedral angle above this (degrees) are kept. Default 30
    /// (MeshLab's default).
    pub feature_angle_deg: f64,
}

impl Default for RemeshParams {
    fn default() -> Self {
        RemeshParams {
            target_edge_length: 0.0,
            iterations: 10,
            feature_angle_deg: 30.0,
        }
    }
}

/// The default target edge length: that of an equilateral mesh of the input's area with as
/// many vertices as the input (so the vertex count, and the cost of segmenting, stays about
/// the same), but at most 2 % of the bounding-box diagonal (so that a coarse CAD tessellation
/// gets enough vertices to be homogeneous; MeshLab's own default is 1 %).
pub fn default_target_edge_length(mesh: &Mesh) -> f64 {
    let info = mesh.topology.info;
    let n = (info.n_vertices - info.n_unreferenced_vertices).max(1) as f64;
    let equilateral = (2.0 * info.surface_area / (3f64.sqrt() * n)).sqrt();
    equilateral.min(0.02 * info.bbox_diagonal)
}

/// A remeshed surface.
pub struct Remeshed {
    pub mesh: Mesh,
    /// The target edge length used.
    pub target_edge_length: f64,
    /// Feature edges of the input (dihedral, border, non-manifold).
    pub n_feature_edges: usize,
}

const DEAD: u32 = u32::MAX;

struct Work {
    pos: Vec<DVec3>,
    tris: Vec<[u32; 3]>,
    vf: Vec<Vec<u32>>,
    feature: EdgeSet,
    on_feature: Vec<bool>,
    /// Splitting fails with `TooLarge` beyond this many faces (the memory limit's share).
    max_faces: usize,
    memory_limit: usize,
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

fn normal(p: [DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

impl Work {
    fn corners(&self, t: [u32; 3]) -> [DVec3; 3] {
        t.map(|v| self.pos[v as usize])
    }
    fn edge_faces(&self, a: u32, b: u32) -> Vec<u32> {
        self.vf[a as usize]
            .iter()
            .copied()
            .filter(|&f| self.tris[f as usize].contains(&b))
            .collect()
    }
    fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.vf[v as usize]
            .iter()
            .flat_map(|&f| self.tris[f as usize])
            .filter(|&x| x != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }
    fn is_border_vertex(&self, v: u32) -> bool {
        self.neighbours(v)
            .iter()
            .any(|&u| self.edge_faces(v, u).len() != 2)
    }
    fn set_face(&mut self, f: u32, t: [u32; 3]) {
        let old = self.tris[f as usize];
        for v in old {
            if !t.contains(&v) {
                self.vf[v as usize].retain(|&g| g != f);
            }
        }
        for v in t {
            if !old.contains(&v) {
                self.vf[v as usize].push(f);
            }
        }
        self.tris[f as usize] = t;
    }
    fn add_face(&mut self, t: [u32; 3]) {
        let f = self.tris.len() as u32;
        self.tris.push(t);
        for v in t {
            self.vf[v as usize].push(f);
        }
    }
    fn kill_face(&mut self, f: u32) {
        for v in self.tris[f as usize] {
            self.vf[v as usize].retain(|&g| g != f);
        }
        self.tris[f as usize] = [DEAD; 3];
    }
    fn alive_edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = self
            .tris
            .iter()
            .filter(|t| t[0] != DEAD)
            .flat_map(|t| [key(t[0], t[1]), key(t[1], t[2]), key(t[2], t[0])])
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }
    fn len(&self, a: u32, b: u32) -> f64 {
        self.pos[a as usize].distance(self.pos[b as usize])
    }

    fn split_long_edges(&mut self, high: f64, progress: &mut Progress) -> Result<usize> {
        const STAGE: &str = "remesh-split";
        progress.report(0.0, STAGE)?;
        let mut count = 0;
        for pass in 0..32 {
            let mut long: Vec<(f64, u32, u32)> = self
                .alive_edges()
                .into_iter()
                .map(|(a, b)| (self.len(a, b), a, b))
                .filter(|e| e.0 > high)
                .collect();
            if long.is_empty() {
                break;
            }
            long.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
            self.reserve_for_splits(&long)?;
            // The number of passes is not known in advance: pass i reports within
            // [1 - 2^-i, 1 - 2^-(i+1)] of the step, so the fraction only grows.
            let (from, to) = (1.0 - 0.5f32.powi(pass), 1.0 - 0.5f32.powi(pass + 1));
            let n_long = long.len();
            for (i, (_, a, b)) in long.into_iter().enumerate() {
                if i % REPORT_EVERY == REPORT_EVERY - 1 {
                    progress.report(from + (to - from) * i as f32 / n_long as f32, STAGE)?;
                }
                let faces = self.edge_faces(a, b);
                if faces.is_empty() {
                    continue;
                }
                let m = self.pos.len() as u32;
                self.pos
                    .push(0.5 * (self.pos[a as usize] + self.pos[b as usize]));
                self.vf.push(Vec::new());
                let feature = self.feature.remove(&key(a, b));
                self.on_feature.push(feature);
                if feature {
                    self.feature.insert(key(a, m));
                    self.feature.insert(key(m, b));
                }
                for f in faces {
                    let t = self.tris[f as usize];
                    // Rotate so that the edge is (t[0], t[1]) in winding order.
                    let k = (0..3)
                        .find(|&k| key(t[k], t[(k + 1) % 3]) == key(a, b))
                        .unwrap_or(0);
                    let (x, y, z) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                    self.set_face(f, [x, m, z]);
                    self.add_face([m, y, z]);
                }
                if self.tris.len() > self.max_faces {
                    return Err(Error::too_large(format!(
                        "the remeshing grew past {} faces, the most that the memory limit of {} bytes allows (about {REMESH_BYTES_PER_FACE} bytes per face): give a longer target edge length",
                        self.max_faces, self.memory_limit
                    )));
                }
                count += 1;
            }
        }
        Ok(count)
    }

    /// Reserves, fallibly, what splitting these edges adds (a vertex each, a face per face
    /// around each, one more feature edge per feature edge), so that the pass's pushes do not
    /// reallocate and running out of memory is `TooLarge` here instead of an abort. Splitting
    /// one edge leaves the face counts of the others as they were, so the sum is exact; faces
    /// past `max_faces` are not reserved, the pass stops there anyway.
    fn reserve_for_splits(&mut self, long: &[(f64, u32, u32)]) -> Result<()> {
        let faces: usize = long
            .iter()
            .map(|&(_, a, b)| self.edge_faces(a, b).len())
            .sum();
        let faces = faces.min(self.max_faces.saturating_sub(self.tris.len()) + 16);
        let features = long
            .iter()
            .filter(|&&(_, a, b)| self.feature.contains(&key(a, b)))
            .count();
        let vertices = long.len();
        let failed = |_| {
            Error::too_large(format!(
                "cannot allocate the remeshing's next {vertices} vertices and {faces} faces"
            ))
        };
        self.pos.try_reserve(vertices).map_err(failed)?;
        self.vf.try_reserve(vertices).map_err(failed)?;
        self.on_feature.try_reserve(vertices).map_err(failed)?;
        self.tris.try_reserve(faces).map_err(failed)?;
        self.feature.try_reserve(features).map_err(failed)
    }

    fn collapse_short_edges(
        &mut self,
        low: f64,
        high: f64,
        progress: &mut Progress,
    ) -> Result<usize> {
        const STAGE: &str = "remesh-collapse";
        progress.report(0.0, STAGE)?;
        let mut short: Vec<(f64, u32, u32)> = self
            .alive_edges()
            .into_iter()
            .map(|(a, b)| (self.len(a, b), a, b))
            .filter(|e| e.0 < low)
            .collect();
        short.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        let mut count = 0;
        let n_short = short.len();
        for (i, (_, a, b)) in short.into_iter().enumerate() {
            tick(progress, i, n_short, STAGE)?;
            let faces = self.edge_faces(a, b);
            if faces.len() != 2 || self.len(a, b) >= low {
                continue; // gone, a border or non-manifold edge, or grown
            }
            let (fa, fb) = (self.on_feature[a as usize], self.on_feature[b as usize]);
            if fa && fb {
                continue;
            }
            // Keep s, remove r; a feature vertex always stays where it is.
            let (s, r) = if fb { (b, a) } else { (a, b) };
            if self.is_border_vertex(r) {
                continue;
            }
            let target = if fa || fb {
                self.pos[s as usize]
            } else {
                0.5 * (self.pos[a as usize] + self.pos[b as usize])
            };
            // Link condition: the common neighbours are exactly the two opposite vertices.
            let (ns, nr) = (self.neighbours(s), self.neighbours(r));
            let common = ns.iter().filter(|v| nr.binary_search(v).is_ok()).count();
            if common != 2 || ns.len() + nr.len() < 8 {
                continue;
            }
            // No edge longer than `high`, no folded or degenerate face around r.
            let mut ok = true;
            for &f in &self.vf[r as usize] {
                let t = self.tris[f as usize];
                if t.contains(&s) {
                    continue;
                }
                let old = normal(self.corners(t));
                let mut p = self.corners(t);
                for k in 0..3 {
                    if t[k] == r {
                        p[k] = target;
                    }
                }
                let new = normal(p);
                if new.dot(old) <= 0.2 * old.length() * new.length() || new.length() <= 1e-14 {
                    ok = false;
                    break;
                }
                if t.iter()
                    .any(|&v| v != r && target.distance(self.pos[v as usize]) > high)
                {
                    ok = false;
                    break;
                }
            }
            if ok && !fa && !fb {
                // s moves too: its faces must not fold either.
                for &f in &self.vf[s as usize] {
                    let t = self.tris[f as usize];
                    if t.contains(&r) {
                        continue;
                    }
                    let old = normal(self.corners(t));
                    let p = t.map(|v| if v == s { target } else { self.pos[v as usize] });
                    let new = normal(p);
                    if new.dot(old) <= 0.2 * old.length() * new.length()
                        || t.iter()
                            .any(|&v| v != s && target.distance(self.pos[v as usize]) > high)
                    {
                        ok = false;
                        break;
                    }
                }
            }
            if !ok {
                continue;
            }
            for f in faces {
                self.kill_face(f);
            }
            for f in self.vf[r as usize].clone() {
                let t = self.tris[f as usize].map(|v| if v == r { s } else { v });
                self.set_face(f, t);
            }
            self.pos[s as usize] = target;
            count += 1;
        }
        Ok(count)
    }

    fn flip_edges(&mut self, progress: &mut Progress) -> Result<usize> {
        const STAGE: &str = "remesh-flip";
        progress.report(0.0, STAGE)?;
        let mut count = 0;
        let target = |w: &Work, v: u32| if w.is_border_vertex(v) { 4 } else { 6 };
        let edges = self.alive_edges();
        let n_edges = edges.len();
        for (i, (a, b)) in edges.into_iter().enumerate() {
            tick(progress, i, n_edges, STAGE)?;
            if self.feature.contains(&(a, b)) {
                continue;
            }
            let faces = self.edge_faces(a, b);
            if faces.len() != 2 {
                continue;
            }
            let (f, g) = (faces[0], faces[1]);
            let (t, u) = (self.tris[f as usize], self.tris[g as usize]);
            // Orient: t = (x, y, c) with (x, y) = the edge in t's winding; u then has (y, x, d).
            let k = (0..3)
                .find(|&k| key(t[k], t[(k + 1) % 3]) == (a, b))
                .unwrap_or(0);
            let (x, y, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let Some(d) = u.iter().copied().find(|&v| v != x && v != y) else {
                continue;
            };
            let consistent = (0..3).any(|j| u[j] == y && u[(j + 1) % 3] == x);
            if !consistent || c == d || !self.edge_faces(c, d).is_empty() {
                continue;
            }
            let val = |w: &Work, v: u32| w.neighbours(v).len() as i64;
            let (va, vb, vc, vd) = (val(self, x), val(self, y), val(self, c), val(self, d));
            if va <= 3 || vb <= 3 {
                continue;
            }
            let (ta, tb, tc, td) = (
                target(self, x),
                target(self, y),
                target(self, c),
                target(self, d),
            );
            let before = (va - ta).abs() + (vb - tb).abs() + (vc - tc).abs() + (vd - td).abs();
            let after = (va - 1 - ta).abs()
                + (vb - 1 - tb).abs()
                + (vc + 1 - tc).abs()
                + (vd + 1 - td).abs();
            if after >= before {
                continue;
            }
            let (n1, n2) = (normal(self.corners(t)), normal(self.corners(u)));
            let (m1, m2) = (
                normal(self.corners([c, x, d])),
                normal(self.corners([c, d, y])),
            );
            let avg = n1.normalize_or_zero() + n2.normalize_or_zero();
            if m1.dot(avg) <= 0.0
                || m2.dot(avg) <= 0.0
                || m1.length() < 1e-14
                || m2.length() < 1e-14
            {
                continue;
            }
            // Do not flip across a crease (the two faces far from coplanar).
            if n1.normalize_or_zero().dot(n2.normalize_or_zero()) < 0.5 {
                continue;
            }
            self.set_face(f, [c, x, d]);
            self.set_face(g, [c, d, y]);
            count += 1;
        }
        Ok(count)
    }

    fn relax(&mut self, progress: &mut Progress) -> Result<()> {
        const STAGE: &str = "remesh-relax";
        progress.report(0.0, STAGE)?;
        let n = self.pos.len();
        let mut next = self.pos.clone();
        for v in 0..n as u32 {
            tick(progress, v as usize, n, STAGE)?;
            if self.on_feature[v as usize] || self.vf[v as usize].is_empty() {
                continue;
            }
            if self.is_border_vertex(v) {
                continue;
            }
            let nb = self.neighbours(v);
            let q = nb.iter().map(|&u| self.pos[u as usize]).sum::<DVec3>() / nb.len() as f64;
            let nrm = self.vf[v as usize]
                .iter()
                .map(|&f| normal(self.corners(self.tris[f as usize])))
                .sum::<DVec3>()
                .normalize_or_zero();
            let p = self.pos[v as usize];
            let d = q - p;
            next[v as usize] = p + d - nrm * nrm.dot(d);
        }
        self.pos = next;
        Ok(())
    }

    fn project(&mut self, locator: &SurfaceLocator, progress: &mut Progress) -> Result<()> {
        const STAGE: &str = "remesh-project";
        progress.report(0.0, STAGE)?;
        let n = self.pos.len();
        for v in 0..n {
            tick(progress, v, n, STAGE)?;
            if self.on_feature[v] || self.vf[v].is_empty() {
                continue;
            }
            if let Some(hit) = locator.closest(self.pos[v]) {
                self.pos[v] = hit.point;
            }
        }
        Ok(())
    }

    /// The live vertices and faces, renumbered in order.
    fn compact(&self) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut map = vec![DEAD; self.pos.len()];
        let mut pos = Vec::new();
        for (v, faces) in self.vf.iter().enumerate() {
            if !faces.is_empty() {
                map[v] = pos.len() as u32;
                pos.push(self.pos[v]);
            }
        }
        let tris = self
            .tris
            .iter()
            .filter(|t| t[0] != DEAD)
            .map(|t| t.map(|v| map[v as usize]))
            .collect();
        (pos, tris)
    }
}

/// Feature edges of a mesh: dihedral angle above `angle_deg`, border or non-manifold.
pub fn feature_edges(mesh: &Mesh, angle_deg: f64) -> EdgeSet {
    let cos_limit = angle_deg.to_radians().cos();
    let mut by_edge: HashMap<(u32, u32), Vec<usize>, foldhash::fast::FixedState> =
        HashMap::default();
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b {
                by_edge.entry(key(a, b)).or_default().push(f);
            }
        }
    }
    let mut out = EdgeSet::default();
    for (e, faces) in by_edge {
        let feature = match faces.as_slice() {
            [f, g] => {
                let n1 = normal(mesh.corners(*f)).normalize_or_zero();
                let n2 = normal(mesh.corners(*g)).normalize_or_zero();
                // Degenerate faces have no normal: not a feature by angle.
                n1 != DVec3::ZERO && n2 != DVec3::ZERO && n1.dot(n2) < cos_limit
            }
            _ => true,
        };
        if feature {
            out.insert(e);
        }
    }
    out
}

/// Remeshes `mesh` towards edges of length L (see the module doc). Degenerate faces with a
/// repeated index are dropped first; unreferenced vertices are not carried over. Fails with
/// `InvalidMesh` when no face is left, or when the default L is asked of a zero-area surface.
pub fn isotropic_remesh(mesh: &Mesh, params: &RemeshParams) -> Result<Remeshed> {
    isotropic_remesh_with_progress(mesh, params, usize::MAX, &mut Progress::none())
}

/// The most faces a remeshing may make, whatever the memory limit.
pub const MAX_FACES: usize = 50_000_000;

/// Faces the remeshing at L is expected to make, at most, per input face: those of its area
/// at L (twice those of an equilateral tiling: the split passes overshoot before collapses
/// thin them out), or, for a needle or zero-area face, those that the splitting of its long
/// edges makes — measured: each halving of a needle's length triples its faces (its three
/// edges stay long: the two halves of the split side and the new edge to the far corner), so
/// a needle of longest edge e ends in about (e / L)^log2(3) faces, twice that for safety.
/// `NumericalFailure` when the area or an edge length overflows a double.
fn expected_faces(mesh: &Mesh, l: f64) -> Result<f64> {
    let equilateral = 3f64.sqrt() / 4.0;
    let mut total = 0.0;
    for t in &mesh.triangles {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let p = t.map(|v| mesh.positions[v as usize]);
        let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        let longest = (0..3)
            .map(|k| p[k].distance(p[(k + 1) % 3]))
            .fold(0.0, f64::max);
        if !(area.is_finite() && longest.is_finite()) {
            return Err(Error::numerical(format!(
                "a face's area ({area}) or edge length ({longest}) overflows a double: scale the mesh down to remesh it"
            )));
        }
        // Divided by l twice rather than by l², which can overflow where area / l does not.
        let by_area = area / equilateral / l / l;
        let by_splits = (longest / l).powf(3f64.log2());
        total += 2.0 * by_area.max(by_splits).max(1.0);
    }
    Ok(total)
}

/// Bytes the remesher holds per output face: its working mesh with per-vertex face lists, the
/// input's closest-point grid and the output's topology. Measured: peak RSS grows by about 190
/// bytes per face (a sphere remeshed to 0.29 M and 1.15 M faces: 79 MB and 243 MB).
pub const REMESH_BYTES_PER_FACE: f64 = 200.0;

/// [`isotropic_remesh`] with a memory limit and progress reports (see the module doc): the
/// output's expected size (per face, from its area at L or, for a needle or a zero-area face,
/// from the splitting of its long edges) is refused with `ErrorKind::TooLarge` above
/// `MAX_FACES` or `REMESH_BYTES_PER_FACE` × faces above `memory_limit`, before anything is
/// allocated, and the splitting stops with `TooLarge` should it grow past that share of the
/// limit all the same; a false from the progress callback ends it with
/// `ErrorKind::Cancelled`, nothing kept.
pub fn isotropic_remesh_with_progress(
    mesh: &Mesh,
    params: &RemeshParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Remeshed> {
    // The parameters first, so that a NaN or negative length is named as given (it used to
    // fall through to the default length, which the message then named).
    let asked = params.target_edge_length;
    if !(asked >= 0.0 && asked.is_finite()) {
        return Err(Error::invalid_argument(format!(
            "target edge length {asked}: it must be positive and finite (0: the default)"
        )));
    }
    if !(0.0..=180.0).contains(&params.feature_angle_deg) {
        return Err(Error::invalid_argument(format!(
            "feature angle {} degrees: it must be in [0, 180]",
            params.feature_angle_deg
        )));
    }
    let proper = |t: &&[u32; 3]| t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
    if !mesh.triangles.iter().any(|t| proper(&t)) {
        return Err(Error::invalid_mesh(
            "every triangle repeats a vertex index: there is no surface to remesh",
        ));
    }
    if params.target_edge_length == 0.0 && !(mesh.topology.info.surface_area > 0.0) {
        return Err(Error::invalid_mesh(
            "the surface has zero area: give a target edge length",
        ));
    }
    let l = if params.target_edge_length > 0.0 {
        params.target_edge_length
    } else {
        default_target_edge_length(mesh)
    };
    if !(l > 0.0 && l.is_finite()) {
        return Err(Error::invalid_mesh(format!(
            "the default target edge length of this surface is {l}: give a target edge length"
        )));
    }
    let area = mesh.topology.info.surface_area;
    let expected_faces = expected_faces(mesh, l)?;
    if !(expected_faces <= MAX_FACES as f64) {
        return Err(Error::too_large(format!(
            "target edge length {l} on a surface of area {area} would make about {expected_faces:.0} faces, more than {MAX_FACES}"
        )));
    }
    let bytes = expected_faces * REMESH_BYTES_PER_FACE;
    if bytes > memory_limit as f64 {
        return Err(Error::too_large(format!(
            "remeshing at target edge length {l} makes about {expected_faces:.0} faces and needs about {bytes:.0} bytes, over the memory limit of {memory_limit} bytes"
        )));
    }
    // The estimate is not a proof: the splitting itself stops at the faces the memory limit
    // allows, so that no input can make the remesher allocate past it.
    let max_faces = (memory_limit as f64 / REMESH_BYTES_PER_FACE).min(MAX_FACES as f64) as usize;
    progress.report(0.0, "remesh")?;
    let features = feature_edges(mesh, params.feature_angle_deg);
    let n_feature_edges = features.len();
    let mut w = Work {
        pos: mesh.positions.clone(),
        tris: Vec::new(),
        vf: vec![Vec::new(); mesh.n_vertices()],
        feature: features,
        on_feature: vec![false; mesh.n_vertices()],
        max_faces,
        memory_limit,
    };
    for &(a, b) in &w.feature {
        w.on_feature[a as usize] = true;
        w.on_feature[b as usize] = true;
    }
    for t in &mesh.triangles {
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            w.add_face(*t);
        }
    }
    let locator = SurfaceLocator::new(&mesh.positions, &mesh.triangles, l);
    let (low, high) = (0.8 * l, 4.0 / 3.0 * l);
    let rounds = params.iterations.max(1) as f32;
    for round in 0..params.iterations {
        let r = round as f32;
        progress.within(r / rounds, (r + 1.0) / rounds, |p| {
            p.within(0.0, 0.2, |p| w.split_long_edges(high, p))?;
            p.within(0.2, 0.4, |p| w.collapse_short_edges(low, high, p))?;
            p.within(0.4, 0.6, |p| w.flip_edges(p))?;
            p.within(0.6, 0.8, |p| w.relax(p))?;
            p.within(0.8, 1.0, |p| w.project(&locator, p))
        })?;
    }
    let (pos, tris) = w.compact();
    let out = Remeshed {
        mesh: Mesh::new(pos, tris)?,
        target_edge_length: l,
        n_feature_edges,
    };
    progress.report(1.0, "remesh")?;
    Ok(out)
}

/// The closest point of a triangle to `p`, and its barycentric coordinates (Ericson,
/// Real-Time Collision Detection, 5.1.5).
pub fn closest_point_on_triangle(p: DVec3, t: [DVec3; 3]) -> (DVec3, [f64; 3]) {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    // d1 - d3 = |ab|², d2 - d6 = |ac|², (d4 - d3) + (d5 - d6) = |bc|²: an edge of length 0
    // (coincident corners) is never the answer's edge (0 / 0); the other tests handle it.
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 - d3 > 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 - d6 > 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 && (d4 - d3) + (d5 - d6) > 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), [0.0, 1.0 - w, w]);
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE || !denom.is_finite() {
        // A degenerate triangle (collinear corners): the nearest point of its three edges.
        let corners = [a, b, c];
        let mut best = (f64::INFINITY, a, [1.0, 0.0, 0.0]);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let (u, e) = (corners[i], corners[j] - corners[i]);
            let len2 = e.length_squared();
            let s = if len2 > 0.0 {
                ((p - u).dot(e) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = u + e * s;
            let d = q.distance(p);
            if d < best.0 {
                let mut bary = [0.0; 3];
                bary[i] = 1.0 - s;
                bary[j] += s;
                best = (d, q, bary);
            }
        }
        return (best.1, best.2);
    }
    let v = vb / denom;
    let w = vc / denom;
    (a + ab * v + ac * w, [1.0 - v - w, v, w])
}

/// A closest-point query's answer.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub face: u32,
    pub point: DVec3,
    pub bary: [f64; 3],
    pub distance: f64,
}

/// Closest points on a triangle mesh: a uniform grid of cells holding the triangles whose
/// bounding boxes overlap them, searched in growing shells around the query point. Ties
/// (a point equally near two faces, e.g. on their common edge) go to the lower face index.
pub struct SurfaceLocator {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    lo: DVec3,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl SurfaceLocator {
    /// `cell_hint`: a length about the size of the triangles (the grid holds at most about
    /// 4 M cells).
    pub fn new(positions: &[DVec3], triangles: &[[u32; 3]], cell_hint: f64) -> SurfaceLocator {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for t in triangles {
            for &v in t {
                lo = lo.min(positions[v as usize]);
                hi = hi.max(positions[v as usize]);
            }
        }
        if lo.x > hi.x {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let ext = (hi - lo).max(DVec3::splat(1e-12));
        let mut cell = if cell_hint > 0.0 && cell_hint.is_finite() {
            cell_hint
        } else {
            ext.max_element() / 32.0
        };
        while (ext.x / cell).ceil() * (ext.y / cell).ceil() * (ext.z / cell).ceil() > 4e6 {
            cell *= 1.5;
        }
        let dims = [
            ((ext.x / cell).ceil() as usize).max(1),
            ((ext.y / cell).ceil() as usize).max(1),
            ((ext.z / cell).ceil() as usize).max(1),
        ];
        let n_cells = dims[0] * dims[1] * dims[2];
        let cell_range = |t: &[u32; 3]| {
            let p = t.map(|v| positions[v as usize]);
            let (a, b) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            let idx = |q: DVec3| {
                let r = (q - lo) / cell;
                [
                    (r.x.floor().max(0.0) as usize).min(dims[0] - 1),
                    (r.y.floor().max(0.0) as usize).min(dims[1] - 1),
                    (r.z.floor().max(0.0) as usize).min(dims[2] - 1),
                ]
            };
            (idx(a), idx(b))
        };
        let mut counts = vec![0u32; n_cells + 1];
        let each_cell = |t: &[u32; 3], f: &mut dyn FnMut(usize)| {
            let (a, b) = cell_range(t);
            for z in a[2]..=b[2] {
                for y in a[1]..=b[1] {
                    for x in a[0]..=b[0] {
                        f((z * dims[1] + y) * dims[0] + x);
                    }
                }
            }
        };
        for t in triangles {
            each_cell(t, &mut |c| counts[c + 1] += 1);
        }
        for c in 0..n_cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[n_cells] as usize];
        for (f, t) in triangles.iter().enumerate() {
            each_cell(t, &mut |c| {
                items[fill[c] as usize] = f as u32;
                fill[c] += 1;
            });
        }
        SurfaceLocator {
            positions: positions.to_vec(),
            triangles: triangles.to_vec(),
            lo,
            cell,
            dims,
            start: counts,
            items,
        }
    }

    /// The closest point of the mesh to `p` (None for a mesh without triangles).
    pub fn closest(&self, p: DVec3) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let r = (p - self.lo) / self.cell;
        let c = [r.x, r.y, r.z];
        let home: [i64; 3] =
            std::array::from_fn(|k| (c[k].floor() as i64).clamp(0, self.dims[k] as i64 - 1));
        // How far p lies outside the grid, in cells: shells start counting from there.
        let outside = (0..3)
            .map(|k| (-c[k]).max(c[k] - self.dims[k] as f64).max(0.0))
            .fold(0.0, f64::max);
        let max_shell = *self.dims.iter().max().unwrap() as i64;
        // A triangle in several cells is measured once per cell: the same distance again
        // never replaces the best, and remembering which were seen cost more than measuring.
        let mut best: Option<Hit> = None;
        for shell in 0..=max_shell {
            for z in home[2] - shell..=home[2] + shell {
                for y in home[1] - shell..=home[1] + shell {
                    for x in home[0] - shell..=home[0] + shell {
                        let on_shell = (x - home[0]).abs() == shell
                            || (y - home[1]).abs() == shell
                            || (z - home[2]).abs() == shell;
                        if !on_shell
                            || x < 0
                            || y < 0
                            || z < 0
                            || x >= self.dims[0] as i64
                            || y >= self.dims[1] as i64
                            || z >= self.dims[2] as i64
                        {
                            continue;
                        }
                        let cell =
                            ((z as usize * self.dims[1]) + y as usize) * self.dims[0] + x as usize;
                        let (s, e) = (self.start[cell] as usize, self.start[cell + 1] as usize);
                        for &f in &self.items[s..e] {
                            let t = self.triangles[f as usize].map(|v| self.positions[v as usize]);
                            let (q, bary) = closest_point_on_triangle(p, t);
                            let d = q.distance(p);
                            let better = match &best {
                                None => true,
                                Some(b) => d < b.distance || (d == b.distance && f < b.face),
                            };
                            if better {
                                best = Some(Hit {
                                    face: f,
                                    point: q,
                                    bary,
                                    distance: d,
                                });
                            }
                        }
                    }
                }
            }
            if let Some(b) = &best {
                // Everything not yet seen is more than (shell - outside) cells away... use a
                // safe bound: a cell outside the searched cube is at least `shell` cells
                // (minus the part of p's own cell) from p.
                if b.distance < (shell as f64 - outside).max(0.0) * self.cell {
                    break;
                }
            }
        }
        best
    }
}
