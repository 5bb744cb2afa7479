//! Graph and cotangent Laplacians of a mesh (the Fiedler paper's Sect. 3.1 and 3.3), as
//! edge weights plus a diagonal mass, so that the eigen solver works with L u = λ M u.
//!
//! * unit weights: w_ij = 1 on every mesh edge, M = I — the paper's eq. (1) with w_ij = 1,
//!   L = D − W (eq. 2), topology only;
//! * cotangent weights: w_ij = (cot α_ij + cot β_ij)/2, M = barycentric lumped area — the
//!   "mixed approach" the paper cites ([13]): a discretisation of the Laplace–Beltrami operator
//!   (eq. 4), robust to non-homogeneous sampling.

use crate::error::{Error, Result, try_vec};
use crate::geometry::mesh::Mesh;

/// Where the edge weights of the Laplacian come from. `Gcf`: the affinity of the GCF metric
/// (`gcf_segmentation::gcf_laplacian`), which needs the metric computed first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Weights {
    Unit,
    Cotangent,
    Gcf,
}

/// Relative size of the regularisation added to cotangent weights and masses so that faces
/// without usable geometry (zero area) keep their vertices connected and massive.
pub const COTAN_REGULARISATION: f64 = 1e-8;

/// L = Σ_e w_e (δ_a − δ_b)(δ_a − δ_b)ᵀ over the mesh's unique edges, and the diagonal mass M.
#[derive(Clone, Debug)]
pub struct Laplacian {
    pub weights: Weights,
    /// One weight per edge of `mesh.topology.edges`.
    pub edge_weights: Vec<f64>,
    pub mass: Vec<f64>,
}

pub fn laplacian(mesh: &Mesh, weights: Weights) -> Result<Laplacian> {
    match weights {
        Weights::Unit => Ok(Laplacian {
            weights,
            edge_weights: try_vec(mesh.topology.edges.len(), 1.0, "edge weights")?,
            mass: try_vec(mesh.n_vertices(), 1.0, "vertex masses")?,
        }),
        Weights::Cotangent => cotangent_laplacian(mesh),
        Weights::Gcf => Err(crate::error::Error::not_ready(
            "GCF weights need the GCF metric: compute it first (gcfseg_compute_gcf_metric)",
        )),
    }
}

fn edge_index(edges: &[[u32; 2]], a: u32, b: u32) -> usize {
    let key = [a.min(b), a.max(b)];
    edges
        .binary_search(&key)
        .expect("every face edge is in the edge list")
}

fn cotangent_laplacian(mesh: &Mesh) -> Result<Laplacian> {
    let edges = &mesh.topology.edges;
    let mut w = try_vec(edges.len(), 0.0f64, "edge weights")?;
    let mut mass = try_vec(mesh.n_vertices(), 0.0f64, "vertex masses")?;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if mesh.is_degenerate(t) {
            continue; // no geometry: connected only through the regularisation below
        }
        let p = mesh.corners(t);
        let double_area = (p[1] - p[0]).cross(p[2] - p[0]).length();
        if !double_area.is_finite() {
            // Huge coordinates (1e300): the masses (areas) are not representable.
            return Err(Error::numerical(
                "cotangent weights overflowed: coordinates are too large",
            ));
        }
        // Cotangents do not depend on the scale: computed on the face's own (exactly, by a
        // power of two), so that tiny coordinates (1e-310) do not underflow them into 0 / 0.
        let q = crate::geometry::mesh::on_own_scale(p);
        let scaled_double_area = (q[1] - q[0]).cross(q[2] - q[0]).length();
        for k in 0..3 {
            // The angle at corner k is opposite the edge (k+1, k+2).
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let (u, v) = (q[i] - q[k], q[j] - q[k]);
            let cot = u.dot(v) / scaled_double_area;
            w[edge_index(edges, tri[i], tri[j])] += 0.5 * cot;
            mass[tri[k] as usize] += double_area / 6.0;
        }
    }
    let mean_abs_w = mean(w.iter().map(|x| x.abs()));
    let mean_mass = mean(mass.iter().copied().filter(|&m| m > 0.0));
    if !(mean_abs_w.is_finite() && mean_mass.is_finite()) {
        return Err(Error::numerical(
            "cotangent weights overflowed: coordinates are too large",
        ));
    }
    // Without any usable face (all degenerate) fall back to unit scales.
    let w_reg = COTAN_REGULARISATION * if mean_abs_w > 0.0 { mean_abs_w } else { 1.0 };
    let m_reg = COTAN_REGULARISATION * if mean_mass > 0.0 { mean_mass } else { 1.0 };
    for x in &mut w {
        *x += w_reg;
    }
    for m in &mut mass {
        *m = m.max(m_reg);
    }
    Ok(Laplacian {
        weights: Weights::Cotangent,
        edge_weights: w,
        mass,
    })
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for v in values {
        sum += v;
        count += 1;
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// The Laplacian of one connected component in local numbering: `vertices[local] = global`.
#[derive(Clone, Debug)]
pub struct LocalLaplacian {
    pub n: usize,
    /// (i, j, w) with i < j in local numbering.
    pub edges: Vec<(u32, u32, f64)>,
    pub mass: Vec<f64>,
}

impl LocalLaplacian {
    /// Restricts a mesh Laplacian to the vertices listed (sorted, global ids). Edges leaving
    /// the set are dropped, which is what a sub-mesh or a component wants.
    pub fn restrict(mesh: &Mesh, lap: &Laplacian, vertices: &[u32]) -> Result<LocalLaplacian> {
        let mut local = try_vec(mesh.n_vertices(), u32::MAX, "local index")?;
        for (l, &g) in vertices.iter().enumerate() {
            local[g as usize] = l as u32;
        }
        let mut edges = Vec::new();
        for (e, &[a, b]) in mesh.topology.edges.iter().enumerate() {
            let (la, lb) = (local[a as usize], local[b as usize]);
            if la != u32::MAX && lb != u32::MAX {
                edges.push((la.min(lb), la.max(lb), lap.edge_weights[e]));
            }
        }
        let mass = vertices.iter().map(|&g| lap.mass[g as usize]).collect();
        Ok(LocalLaplacian {
            n: vertices.len(),
            edges,
            mass,
        })
    }

    /// Degree (diagonal of L) per vertex.
    pub fn degrees(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.n];
        for &(i, j, w) in &self.edges {
            d[i as usize] += w;
            d[j as usize] += w;
        }
        d
    }

    /// y = L x.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for &(i, j, w) in &self.edges {
            let (i, j) = (i as usize, j as usize);
            let diff = w * (x[i] - x[j]);
            y[i] += diff;
            y[j] -= diff;
        }
    }

    /// Dense L, row-major; for tests and the small-mesh solver.
    pub fn dense(&self) -> Vec<f64> {
        let n = self.n;
        let mut a = vec![0.0; n * n];
        for &(i, j, w) in &self.edges {
            let (i, j) = (i as usize, j as usize);
            a[i * n + i] += w;
            a[j * n + j] += w;
            a[i * n + j] -= w;
            a[j * n + i] -= w;
        }
        a
    }
}
