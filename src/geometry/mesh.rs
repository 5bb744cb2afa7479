//! The triangle mesh held by a handle: its validation, and the facts about its topology that the
//! rest of the pipeline (and `gcfseg_mesh_info`) needs — edges, connected components, boundary and
//! non-manifold counts, degenerate and unreferenced elements.

use crate::error::{Error, Result, try_vec};
use glam::DVec3;

/// A face whose area is below this fraction of its longest edge squared counts as degenerate:
/// it has no usable geometry (cotangent weights, normals), only connectivity.
pub const DEGENERATE_AREA_RATIO: f64 = 1e-12;

/// Marks "no segment": unreferenced vertices never get a label.
pub const NO_LABEL: u32 = u32::MAX;

#[derive(Clone, Debug)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    pub topology: Topology,
}

/// An undirected edge `(a, b)` with `a < b` and the faces that contain it.
#[derive(Clone, Debug)]
pub struct Topology {
    /// Unique undirected edges, sorted, `a < b`.
    pub edges: Vec<[u32; 2]>,
    /// Number of faces incident to each edge in `edges`.
    pub edge_face_count: Vec<u32>,
    /// Component id per vertex (`NO_LABEL` for unreferenced vertices), numbered in order of
    /// each component's smallest vertex index.
    pub vertex_component: Vec<u32>,
    pub n_components: usize,
    pub info: MeshInfo,
}

/// What `gcfseg_mesh_info` reports. Mirrors `gcfseg_mesh_info` in the C API.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshInfo {
    pub n_vertices: usize,
    pub n_faces: usize,
    pub n_edges: usize,
    pub n_components: usize,
    pub n_boundary_edges: usize,
    pub n_nonmanifold_edges: usize,
    pub n_nonmanifold_vertices: usize,
    pub n_degenerate_faces: usize,
    pub n_duplicate_faces: usize,
    pub n_unreferenced_vertices: usize,
    pub surface_area: f64,
    pub bbox_diagonal: f64,
}

impl Mesh {
    /// Copies and validates the caller's arrays. Rejected: no vertex, no triangle, a non-finite
    /// coordinate, an index out of range. Accepted with a defined result: everything else
    /// (boundaries, several components, non-manifold, repeated indices, zero-area, duplicates).
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Mesh> {
        let n = positions.len();
        if n == 0 {
            return Err(Error::invalid_mesh("the mesh has no vertices"));
        }
        if triangles.is_empty() {
            return Err(Error::invalid_mesh(format!(
                "the mesh has {n} vertices but no triangles: there is nothing to segment"
            )));
        }
        if n >= NO_LABEL as usize {
            return Err(Error::too_large(format!(
                "{n} vertices: at most {} are supported (indices are 32-bit)",
                NO_LABEL - 1
            )));
        }
        if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(Error::invalid_mesh(format!(
                "vertex {i} has a non-finite coordinate ({}, {}, {})",
                p.x, p.y, p.z
            )));
        }
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
                return Err(Error::invalid_mesh(format!(
                    "triangle {t} references vertex {v} but there are {n} vertices"
                )));
            }
        }
        let topology = Topology::build(&positions, &triangles)?;
        Ok(Mesh {
            positions,
            triangles,
            topology,
        })
    }

    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|v| self.positions[v as usize])
    }

    /// True when the face repeats an index or has (numerically) zero area.
    pub fn is_degenerate(&self, t: usize) -> bool {
        is_degenerate_face(self.triangles[t], self.corners(t))
    }
}

pub fn is_degenerate_face(tri: [u32; 3], p: [DVec3; 3]) -> bool {
    if has_repeated_index(tri) {
        return true;
    }
    // Compared on the face's own scale: corners divided by a power of two near their largest
    // coordinate, then edges by one near their largest component (both exact), so that the
    // test is the same at 1e300 (where the squares overflow) and 1e-300 (where they underflow).
    let s = power_of_two_below(p.iter().map(|q| q.abs().max_element()).fold(0.0, f64::max));
    if s == 0.0 {
        return true;
    }
    let q = p.map(|x| x / s);
    let e = [q[1] - q[0], q[2] - q[1], q[0] - q[2]];
    let m = power_of_two_below(e.iter().map(|x| x.abs().max_element()).fold(0.0, f64::max));
    if m == 0.0 {
        return true;
    }
    let e = e.map(|x| x / m);
    let longest = e.iter().map(|x| x.length_squared()).fold(0.0, f64::max);
    let double_area = e[0].cross(-e[2]).length();
    double_area <= DEGENERATE_AREA_RATIO * longest || longest == 0.0
}

/// A face's corners divided by the power of two at most their largest coordinate (exact): the
/// same shape, coordinates of magnitude below 2, whatever the scale (for cotangents, normals).
pub(crate) fn on_own_scale(p: [DVec3; 3]) -> [DVec3; 3] {
    let s = power_of_two_below(p.iter().map(|q| q.abs().max_element()).fold(0.0, f64::max));
    if s == 0.0 { p } else { p.map(|x| x / s) }
}

/// True when a face names one vertex twice: it has no edges of its own (the header's
/// definitions leave such faces out of the edge and manifoldness counts).
pub fn has_repeated_index(tri: [u32; 3]) -> bool {
    tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]
}

/// The largest power of two at most `x` (x >= 0 finite), `f64::MIN_POSITIVE` for subnormal
/// x (dividing by it is still exact), 0 for 0: dividing by it scales without rounding.
pub(crate) fn power_of_two_below(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else if x < f64::MIN_POSITIVE {
        f64::MIN_POSITIVE
    } else {
        f64::from_bits(x.to_bits() & 0x7ff0_0000_0000_0000)
    }
}

/// Disjoint sets with path halving; union by smaller root so that each set's root is its
/// smallest element, which makes component numbering independent of processing order.
pub struct DisjointSets {
    parent: Vec<u32>,
}

impl DisjointSets {
    pub fn new(n: usize) -> Result<Self> {
        let mut parent = try_vec(n, 0u32, "disjoint sets")?;
        for (i, p) in parent.iter_mut().enumerate() {
            *p = i as u32;
        }
        Ok(DisjointSets { parent })
    }
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// Every (edge, face) incidence with repeated-index edges dropped, sorted by edge then face.
pub(crate) fn edge_incidences(triangles: &[[u32; 3]]) -> Result<Vec<(u32, u32, u32)>> {
    let mut inc = Vec::new();
    inc.try_reserve_exact(triangles.len() * 3)
        .map_err(|_| Error::too_large("cannot allocate the edge list"))?;
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a != b {
                inc.push((a.min(b), a.max(b), t as u32));
            }
        }
    }
    inc.sort_unstable();
    Ok(inc)
}

impl Topology {
    fn build(positions: &[DVec3], triangles: &[[u32; 3]]) -> Result<Topology> {
        let n = positions.len();
        let incidences = edge_incidences(triangles)?;

        let mut edges = Vec::new();
        let mut edge_face_count = Vec::new();
        let mut i = 0;
        while i < incidences.len() {
            let (a, b, _) = incidences[i];
            let mut j = i;
            while j < incidences.len() && incidences[j].0 == a && incidences[j].1 == b {
                j += 1;
            }
            edges.push([a, b]);
            edge_face_count.push((j - i) as u32);
            i = j;
        }
        let counts = EdgeCounts::of(triangles, &incidences)?;

        let mut vertex_sets = DisjointSets::new(n)?;
        let mut referenced = try_vec(n, false, "vertex flags")?;
        for tri in triangles {
            for &v in tri {
                referenced[v as usize] = true;
            }
            vertex_sets.union(tri[0], tri[1]);
            vertex_sets.union(tri[1], tri[2]);
        }
        let mut vertex_component = try_vec(n, crate::geometry::mesh::NO_LABEL, "component ids")?;
        let mut root_component = try_vec(n, crate::geometry::mesh::NO_LABEL, "component ids")?;
        let mut n_components = 0usize;
        for v in 0..n {
            if !referenced[v] {
                continue;
            }
            let r = vertex_sets.find(v as u32) as usize;
            if root_component[r] == NO_LABEL {
                root_component[r] = n_components as u32;
                n_components += 1;
            }
            vertex_component[v] = root_component[r];
        }

        let info = MeshInfo {
            n_vertices: n,
            n_faces: triangles.len(),
            n_edges: counts.edges,
            n_components,
            n_boundary_edges: counts.boundary,
            n_nonmanifold_edges: counts.nonmanifold,
            n_nonmanifold_vertices: counts.nonmanifold_vertices(n, triangles)?,
            n_degenerate_faces: triangles
                .iter()
                .filter(|tri| is_degenerate_face(**tri, tri.map(|v| positions[v as usize])))
                .count(),
            n_duplicate_faces: count_duplicate_faces(triangles)?,
            n_unreferenced_vertices: referenced.iter().filter(|&&r| !r).count(),
            surface_area: triangles
                .iter()
                .map(|tri| face_area(tri.map(|v| positions[v as usize])))
                .sum(),
            bbox_diagonal: bbox_diagonal(positions, &referenced),
        };
        Ok(Topology {
            edges,
            edge_face_count,
            vertex_component,
            n_components,
            info,
        })
    }
}

/// The edge and manifoldness counts of `gcfseg_mesh_info`, by the header's definitions: faces
/// with a repeated index have no edges and belong to no fan, so they are left out of all of
/// them (a face (i, i, j) on the boundary edge i–j leaves it a boundary edge). The pipeline's
/// own edge list (`Topology::edges`) keeps their edges, which link i and j as the faces do.
struct EdgeCounts {
    edges: usize,
    boundary: usize,
    nonmanifold: usize,
    /// Corners linked across manifold edges: each set is a fan.
    corner_sets: DisjointSets,
}

impl EdgeCounts {
    fn of(triangles: &[[u32; 3]], incidences: &[(u32, u32, u32)]) -> Result<EdgeCounts> {
        let mut corner_sets = DisjointSets::new(triangles.len() * 3)?;
        let corner = |t: u32, v: u32| -> u32 {
            let k = triangles[t as usize]
                .iter()
                .position(|&x| x == v)
                .unwrap_or(0);
            t * 3 + k as u32
        };
        let proper: Vec<&(u32, u32, u32)> = incidences
            .iter()
            .filter(|inc| !has_repeated_index(triangles[inc.2 as usize]))
            .collect();
        let (mut edges, mut boundary, mut nonmanifold) = (0, 0, 0);
        let mut i = 0;
        while i < proper.len() {
            let (a, b, _) = *proper[i];
            let mut j = i;
            while j < proper.len() && proper[j].0 == a && proper[j].1 == b {
                j += 1;
            }
            edges += 1;
            match j - i {
                1 => boundary += 1,
                2 => {
                    // Two faces meeting at a manifold edge share the fans of both its ends.
                    let (f, g) = (proper[i].2, proper[i + 1].2);
                    corner_sets.union(corner(f, a), corner(g, a));
                    corner_sets.union(corner(f, b), corner(g, b));
                }
                _ => nonmanifold += 1,
            }
            i = j;
        }
        Ok(EdgeCounts {
            edges,
            boundary,
            nonmanifold,
            corner_sets,
        })
    }

    /// A vertex is non-manifold when its incident faces form more than one fan (faces linked
    /// through manifold edges around it), e.g. two cones touching at their tips.
    fn nonmanifold_vertices(mut self, n: usize, triangles: &[[u32; 3]]) -> Result<usize> {
        // The root of a corner set is its smallest corner; a vertex is non-manifold when it
        // owns corners whose roots differ. Count, per vertex, the corners that are their own
        // root.
        let mut fans = try_vec(n, 0u32, "fan counts")?;
        for (t, tri) in triangles.iter().enumerate() {
            if has_repeated_index(*tri) {
                continue;
            }
            for (k, &v) in tri.iter().enumerate() {
                let c = (t * 3 + k) as u32;
                if self.corner_sets.find(c) == c {
                    fans[v as usize] += 1;
                }
            }
        }
        Ok(fans.iter().filter(|&&f| f > 1).count())
    }
}

fn count_duplicate_faces(triangles: &[[u32; 3]]) -> Result<usize> {
    let mut keys = Vec::new();
    keys.try_reserve_exact(triangles.len())
        .map_err(|_| Error::too_large("cannot allocate the face keys"))?;
    keys.extend(triangles.iter().map(|t| {
        let mut s = *t;
        s.sort_unstable();
        s
    }));
    keys.sort_unstable();
    Ok(keys.windows(2).filter(|w| w[0] == w[1]).count())
}

/// A face's area, computed on the face's own scale (corners divided by a power of two near
/// their largest coordinate, edges by one near their largest component) and scaled back, so
/// that neither the squares nor the cross product overflow or underflow on the way: huge
/// coordinates (1e300) give +inf only when the area itself overflows, never the NaN of
/// inf − inf, and tiny ones (1e-300) give 0 only when the area itself underflows.
fn face_area(p: [DVec3; 3]) -> f64 {
    let s = power_of_two_below(p.iter().map(|q| q.abs().max_element()).fold(0.0, f64::max));
    if s == 0.0 {
        return 0.0;
    }
    let q = p.map(|x| x / s);
    let (e1, e2) = (q[1] - q[0], q[2] - q[0]);
    let m = power_of_two_below(e1.abs().max_element().max(e2.abs().max_element()));
    if m == 0.0 {
        return 0.0;
    }
    0.5 * (e1 / m).cross(e2 / m).length() * m * m * s * s
}

/// The referenced vertices' bounding-box diagonal, computed on the box's own scale like
/// `face_area`: finite and nonzero whenever it is representable (1e300 and 1e-300 alike).
fn bbox_diagonal(positions: &[DVec3], referenced: &[bool]) -> f64 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for (p, _) in positions.iter().zip(referenced).filter(|(_, r)| **r) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if lo.x > hi.x {
        return 0.0;
    }
    let s = power_of_two_below(lo.abs().max_element().max(hi.abs().max_element()));
    if s == 0.0 {
        return 0.0;
    }
    let e = hi / s - lo / s;
    let m = power_of_two_below(e.max_element());
    if m == 0.0 {
        return 0.0;
    }
    (e / m).length() * m * s
}

/// The sub-mesh made of some faces of a mesh: its vertices are those the faces reference,
/// renumbered in increasing order; `vertex_map[local] = global`.
pub struct SubMesh {
    pub mesh: Mesh,
    pub vertex_map: Vec<u32>,
    pub face_map: Vec<u32>,
}

pub fn sub_mesh(mesh: &Mesh, faces: &[u32]) -> Result<SubMesh> {
    let mut local = try_vec(mesh.n_vertices(), NO_LABEL, "vertex map")?;
    for &f in faces {
        for &v in &mesh.triangles[f as usize] {
            local[v as usize] = 0;
        }
    }
    let mut vertex_map = Vec::new();
    for (v, l) in local.iter_mut().enumerate() {
        if *l == 0 {
            *l = vertex_map.len() as u32;
            vertex_map.push(v as u32);
        }
    }
    let positions = vertex_map
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let triangles = faces
        .iter()
        .map(|&f| mesh.triangles[f as usize].map(|v| local[v as usize]))
        .collect();
    Ok(SubMesh {
        mesh: Mesh::new(positions, triangles)?,
        vertex_map,
        face_map: faces.to_vec(),
    })
}
