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
    if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
        return true;
    }
    let longest = (p[1] - p[0])
        .length_squared()
        .max((p[2] - p[1]).length_squared())
        .max((p[0] - p[2]).length_squared());
    let double_area = (p[1] - p[0]).cross(p[2] - p[0]).length();
    double_area <= DEGENERATE_AREA_RATIO * longest || longest == 0.0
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
        let mut corner_sets = DisjointSets::new(triangles.len() * 3)?;
        let corner = |t: u32, v: u32| -> u32 {
            let k = triangles[t as usize]
                .iter()
                .position(|&x| x == v)
                .unwrap_or(0);
            t * 3 + k as u32
        };
        let mut i = 0;
        while i < incidences.len() {
            let (a, b, _) = incidences[i];
            let mut j = i;
            while j < incidences.len() && incidences[j].0 == a && incidences[j].1 == b {
                j += 1;
            }
            edges.push([a, b]);
            edge_face_count.push((j - i) as u32);
            // Two faces meeting at a manifold edge share the fans of both its end points.
            if j - i == 2 {
                let (f, g) = (incidences[i].2, incidences[i + 1].2);
                corner_sets.union(corner(f, a), corner(g, a));
                corner_sets.union(corner(f, b), corner(g, b));
            }
            i = j;
        }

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
            n_edges: edges.len(),
            n_components,
            n_boundary_edges: edge_face_count.iter().filter(|&&c| c == 1).count(),
            n_nonmanifold_edges: edge_face_count.iter().filter(|&&c| c > 2).count(),
            n_nonmanifold_vertices: count_nonmanifold_vertices(n, triangles, &mut corner_sets)?,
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

/// A vertex is non-manifold when its incident faces form more than one fan (faces linked
/// through manifold edges around it), e.g. two cones touching at their tips.
fn count_nonmanifold_vertices(
    n: usize,
    triangles: &[[u32; 3]],
    corner_sets: &mut DisjointSets,
) -> Result<usize> {
    // The root of a corner set is its smallest corner; a vertex is non-manifold when it owns
    // corners whose roots differ. Count, per vertex, the corners that are their own root.
    let mut fans = try_vec(n, 0u32, "fan counts")?;
    for (t, tri) in triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            if tri[..k].contains(&v) {
                continue; // a repeated index is the same corner
            }
            let c = (t * 3 + k) as u32;
            if corner_sets.find(c) == c {
                fans[v as usize] += 1;
            }
        }
    }
    Ok(fans.iter().filter(|&&f| f > 1).count())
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

/// A face's area; when that overflows, computed again on coordinates scaled into [-1, 1], so
/// that huge coordinates (1e300) give +inf (the area itself overflows), never the NaN of
/// inf − inf.
fn face_area(p: [DVec3; 3]) -> f64 {
    let a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
    if a.is_finite() {
        return a;
    }
    let s = p.iter().map(|q| q.abs().max_element()).fold(0.0, f64::max);
    let q = p.map(|x| x / s);
    0.5 * (q[1] - q[0]).cross(q[2] - q[0]).length() * s * s
}

/// The referenced vertices' bounding-box diagonal, scaled like `face_area`: finite whenever
/// it is representable.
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
    let d = (hi - lo).length();
    if d.is_finite() {
        return d;
    }
    let s = lo.abs().max_element().max(hi.abs().max_element());
    (hi / s - lo / s).length() * s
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
