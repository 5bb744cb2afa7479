//! The discrete differential operators of the GCF paper's Sect. 3.3.2 on one connected
//! component, in local numbering: the per-face DEC gradient (eq. 3.10), the cotangent
//! divergence at vertices (eq. 3.11), their composition, the cotangent Laplacian, with each
//! face's contribution weighted (the GCF's 1/|∇φ|), and the lumped (barycentric) vertex areas.
//!
//! Faces of (numerically) zero area have no gradient: they are left out of every operator and
//! keep only their connectivity (their edges stay in the sparsity pattern with weight 0), so
//! nothing divides by a zero area; the vertex areas get a small floor so that every system
//! stays positive definite.

use crate::error::Result;
use crate::geometry::laplacian::COTAN_REGULARISATION;
use crate::geometry::mesh::{Mesh, NO_LABEL};
use glam::DVec3;

pub struct SurfaceOperators {
    pub n: usize,
    /// Component vertex `local` is mesh vertex `vertices[local]`.
    pub vertices: Vec<u32>,
    pub positions: Vec<DVec3>,
    /// Local unique edges (a < b) of every face of the component, degenerate ones included.
    pub edges: Vec<[u32; 2]>,
    /// Faces with geometry, local indices.
    pub faces: Vec<[u32; 3]>,
    pub face_area: Vec<f64>,
    /// (N × e_c) / (2 A_f) for the edge e_c opposite corner c: ∇φ = Σ_c φ_c · grad[f][c] (3.10).
    pub grad: Vec<[DVec3; 3]>,
    /// ½ cot of the angle at corner c: the weight of the edge opposite c in the cotangent
    /// Laplacian (3.11 composed with 3.10).
    pub half_cot: Vec<[f64; 3]>,
    /// Edge index (into `edges`) of the edge opposite corner c.
    pub face_edge: Vec<[u32; 3]>,
    /// Barycentric vertex areas A_i (a third of each incident face), floored.
    pub mass: Vec<f64>,
    pub total_area: f64,
    pub mean_edge_length: f64,
}

impl SurfaceOperators {
    /// The operators of the component made of `vertices` (sorted global ids of one component).
    pub fn new(mesh: &Mesh, vertices: &[u32]) -> Result<SurfaceOperators> {
        let n = vertices.len();
        let mut local = crate::error::try_vec(mesh.n_vertices(), NO_LABEL, "local index")?;
        for (l, &g) in vertices.iter().enumerate() {
            local[g as usize] = l as u32;
        }
        let positions: Vec<DVec3> = vertices
            .iter()
            .map(|&g| mesh.positions[g as usize])
            .collect();
        let mut edges = Vec::new();
        let mut geometric = Vec::new();
        let mut edge_length_sum = 0.0;
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let l = tri.map(|v| local[v as usize]);
            if l[0] == NO_LABEL {
                continue;
            }
            for c in 0..3 {
                let (a, b) = (l[(c + 1) % 3], l[(c + 2) % 3]);
                if a != b {
                    edges.push([a.min(b), a.max(b)]);
                }
            }
            if !mesh.is_degenerate(t) {
                geometric.push(l);
            }
        }
        edges.sort_unstable();
        edges.dedup();
        for &[a, b] in &edges {
            edge_length_sum += (positions[a as usize] - positions[b as usize]).length();
        }
        let edge_index = |a: u32, b: u32| -> u32 {
            edges
                .binary_search(&[a.min(b), a.max(b)])
                .expect("face edge listed") as u32
        };
        let mut ops = SurfaceOperators {
            n,
            vertices: vertices.to_vec(),
            positions,
            faces: Vec::with_capacity(geometric.len()),
            face_area: Vec::with_capacity(geometric.len()),
            grad: Vec::with_capacity(geometric.len()),
            half_cot: Vec::with_capacity(geometric.len()),
            face_edge: Vec::with_capacity(geometric.len()),
            mass: vec![0.0; n],
            total_area: 0.0,
            mean_edge_length: if edges.is_empty() {
                0.0
            } else {
                edge_length_sum / edges.len() as f64
            },
            edges: Vec::new(),
        };
        for l in geometric {
            let p = l.map(|v| ops.positions[v as usize]);
            let normal2 = (p[1] - p[0]).cross(p[2] - p[0]);
            let double_area = normal2.length();
            let unit_normal = normal2 / double_area;
            let mut grad = [DVec3::ZERO; 3];
            let mut half_cot = [0.0; 3];
            let mut face_edge = [0u32; 3];
            for c in 0..3 {
                let (i, j) = ((c + 1) % 3, (c + 2) % 3);
                // e_c runs from corner i to corner j, opposite c; N × e_c points into the
                // face towards c, so φ_c = 1 at c gives a gradient pointing at c.
                grad[c] = unit_normal.cross(p[j] - p[i]) / double_area;
                half_cot[c] = 0.5 * (p[i] - p[c]).dot(p[j] - p[c]) / double_area;
                face_edge[c] = edge_index(l[i], l[j]);
                ops.mass[l[c] as usize] += double_area / 6.0;
            }
            ops.total_area += 0.5 * double_area;
            ops.faces.push(l);
            ops.face_area.push(0.5 * double_area);
            ops.grad.push(grad);
            ops.half_cot.push(half_cot);
            ops.face_edge.push(face_edge);
        }
        let mean_mass = if ops.total_area > 0.0 {
            ops.total_area / n as f64
        } else {
            1.0
        };
        for m in &mut ops.mass {
            *m = m.max(COTAN_REGULARISATION * mean_mass);
        }
        ops.edges = edges;
        Ok(ops)
    }

    /// The gradient of φ on face f (eq. 3.10).
    #[inline]
    pub fn face_gradient(&self, f: usize, phi: &[f64]) -> DVec3 {
        let (t, g) = (&self.faces[f], &self.grad[f]);
        g[0] * phi[t[0] as usize] + g[1] * phi[t[1] as usize] + g[2] * phi[t[2] as usize]
    }

    /// The integrated divergence (eq. 3.11) of a per-face vector field, added into `out`.
    pub fn add_divergence(&self, field: &[DVec3], out: &mut [f64]) {
        for (f, t) in self.faces.iter().enumerate() {
            let x = field[f];
            let p = t.map(|v| self.positions[v as usize]);
            let hc = &self.half_cot[f];
            for c in 0..3 {
                let (i, j) = ((c + 1) % 3, (c + 2) % 3);
                // At corner i: cot at j weights the edge i→c... written per edge: the edge
                // opposite corner c (i→j) carries ½cot_c, contributing to both its ends.
                let e = p[j] - p[i];
                let flux = hc[c] * e.dot(x);
                out[t[i] as usize] += flux;
                out[t[j] as usize] -= flux;
            }
        }
    }

    /// Writes the cotangent Laplacian with face f weighted by `face_weight[f]` (L_w, positive
    /// semi-definite: D·diag(w)·G = −L_w) scaled by `scale`, into the values of a Cholesky
    /// pattern, on top of whatever the diagonal already holds.
    pub fn add_weighted_laplacian(
        &self,
        face_weight: impl Fn(usize) -> f64,
        scale: f64,
        pattern: &crate::numerics::sparse_cholesky::CholeskyPattern,
        values: &mut [f64],
    ) {
        for (f, t) in self.faces.iter().enumerate() {
            let w = scale * face_weight(f);
            let hc = &self.half_cot[f];
            for c in 0..3 {
                let (i, j) = (t[(c + 1) % 3] as usize, t[(c + 2) % 3] as usize);
                let x = w * hc[c];
                values[pattern.edge_slot(self.face_edge[f][c] as usize)] -= x;
                values[pattern.diagonal_slot(i)] += x;
                values[pattern.diagonal_slot(j)] += x;
            }
        }
    }
}

impl SurfaceOperators {
    /// Largest absolute principal curvature per vertex, from the mean curvature normal
    /// (the cotangent Laplacian of the positions) and the angle deficit (Meyer et al. 2003):
    /// κ = |H| + sqrt(max(H² − K, 0)). Boundary vertices use the deficit from π.
    pub fn max_principal_curvature(&self) -> Vec<f64> {
        let n = self.n;
        let mut laplace_x = vec![DVec3::ZERO; n];
        let mut angle_sum = vec![0.0f64; n];
        let mut edge_faces = vec![0u32; self.edges.len()];
        for (f, t) in self.faces.iter().enumerate() {
            let p = t.map(|v| self.positions[v as usize]);
            for c in 0..3 {
                let (i, j) = ((c + 1) % 3, (c + 2) % 3);
                let w = self.half_cot[f][c];
                let d = p[j] - p[i];
                laplace_x[t[i] as usize] += w * d;
                laplace_x[t[j] as usize] -= w * d;
                let (u, v) = (p[i] - p[c], p[j] - p[c]);
                angle_sum[t[c] as usize] += u.angle_between(v);
                edge_faces[self.face_edge[f][c] as usize] += 1;
            }
        }
        let mut on_boundary = vec![false; n];
        for (&[a, b], &count) in self.edges.iter().zip(&edge_faces) {
            if count == 1 {
                on_boundary[a as usize] = true;
                on_boundary[b as usize] = true;
            }
        }
        (0..n)
            .map(|v| {
                let area = self.mass[v];
                let h = laplace_x[v].length() / (2.0 * area);
                let full = if on_boundary[v] {
                    std::f64::consts::PI
                } else {
                    std::f64::consts::TAU
                };
                let k = (full - angle_sum[v]) / area;
                let kappa = h + (h * h - k).max(0.0).sqrt();
                if kappa.is_finite() { kappa } else { 0.0 }
            })
            .collect()
    }
}
