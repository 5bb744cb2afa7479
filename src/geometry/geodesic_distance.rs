//! The initial metric φ0 = d(p, ·) the GCF flow starts from (the GCF paper's Sect. 3.2 notes
//! it "does not have to be the exact geodesics"). Four choices:
//! * the heat method of Crane, Weischedel and Wardetzky (the paper's ref. [5]): heat flow for
//!   t = h² (h the mean edge length), normalised gradient X = −∇u/|∇u| (eq. 3.10), and the
//!   Poisson problem L φ = −∇·X (eq. 3.11) — two factorisations per component, shared by all
//!   sources;
//! * Dijkstra on the edge graph with Euclidean edge lengths;
//! * the Euclidean distance in space;
//! * the GPS distance of Rustamov (the paper's ref. [15], Fig. 3): the Euclidean distance
//!   between (φ_1/√λ_1, …, φ_m/√λ_m), the cotangent Laplace eigenfunctions.

use crate::error::{Error, Result};
use crate::geometry::laplacian::LocalLaplacian;
use crate::geometry::surface_operators::SurfaceOperators;
use crate::numerics::eigen::smallest_nonzero_eigenpairs;
use crate::numerics::sparse_cholesky::{CholeskyFactor, CholeskyPattern, SolveWorkspace};
use crate::progress::Progress;
use glam::DVec3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InitialMetric {
    Heat,
    Dijkstra,
    Euclidean,
    Gps,
}

/// Laplace eigenfunctions in the GPS embedding.
pub const GPS_EIGENFUNCTIONS: usize = 10;

/// What a component needs to evaluate φ0 from any source, built once and shared by threads.
// Built once per component and shared by reference, so the Heat variant's size costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum DistanceSolver<'p> {
    Heat(HeatMethod<'p>),
    Dijkstra(EdgeGraph),
    Euclidean,
    Gps(Vec<[f64; GPS_EIGENFUNCTIONS]>, usize),
}

/// Factorisations of the heat method: A + tL (heat step) and L + εA (Poisson step).
pub struct HeatMethod<'p> {
    heat: CholeskyFactor<'p>,
    poisson: CholeskyFactor<'p>,
}

/// Adjacency with Euclidean edge lengths.
pub struct EdgeGraph {
    xadj: Vec<usize>,
    adj: Vec<(u32, f64)>,
}

impl EdgeGraph {
    pub fn new(ops: &SurfaceOperators) -> EdgeGraph {
        let n = ops.n;
        let mut xadj = vec![0usize; n + 1];
        for &[a, b] in &ops.edges {
            xadj[a as usize + 1] += 1;
            xadj[b as usize + 1] += 1;
        }
        for v in 0..n {
            xadj[v + 1] += xadj[v];
        }
        let mut adj = vec![(0u32, 0.0); xadj[n]];
        let mut fill = xadj.clone();
        for &[a, b] in &ops.edges {
            let len = (ops.positions[a as usize] - ops.positions[b as usize]).length();
            adj[fill[a as usize]] = (b, len);
            fill[a as usize] += 1;
            adj[fill[b as usize]] = (a, len);
            fill[b as usize] += 1;
        }
        EdgeGraph { xadj, adj }
    }

    /// Shortest-path lengths from `source` (ties broken by vertex index: deterministic).
    pub fn dijkstra(&self, source: usize, out: &mut [f64]) {
        out.iter_mut().for_each(|d| *d = f64::INFINITY);
        let mut heap = BinaryHeap::new();
        out[source] = 0.0;
        heap.push(Reverse((OrdF64(0.0), source as u32)));
        while let Some(Reverse((OrdF64(d), v))) = heap.pop() {
            let v = v as usize;
            if d > out[v] {
                continue;
            }
            for &(u, len) in &self.adj[self.xadj[v]..self.xadj[v + 1]] {
                let nd = d + len;
                if nd < out[u as usize] {
                    out[u as usize] = nd;
                    heap.push(Reverse((OrdF64(nd), u)));
                }
            }
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl<'p> DistanceSolver<'p> {
    /// Prepares φ0 for a component.
    pub fn new(
        metric: InitialMetric,
        ops: &SurfaceOperators,
        pattern: &'p CholeskyPattern,
        memory_limit: usize,
        progress: &mut Progress,
    ) -> Result<DistanceSolver<'p>> {
        Ok(match metric {
            InitialMetric::Heat => DistanceSolver::Heat(HeatMethod::new(ops, pattern)?),
            InitialMetric::Dijkstra => DistanceSolver::Dijkstra(EdgeGraph::new(ops)),
            InitialMetric::Euclidean => DistanceSolver::Euclidean,
            InitialMetric::Gps => {
                let (embedding, dims) = gps_embedding(ops, memory_limit, progress)?;
                DistanceSolver::Gps(embedding, dims)
            }
        })
    }

    /// φ0 = d(source, ·) over the component.
    pub fn distances(
        &self,
        ops: &SurfaceOperators,
        source: usize,
        out: &mut [f64],
        ws: &mut SolveWorkspace,
    ) -> Result<()> {
        match self {
            DistanceSolver::Heat(h) => h.distances(ops, source, out, ws),
            DistanceSolver::Dijkstra(g) => g.dijkstra(source, out),
            DistanceSolver::Euclidean => {
                let p = ops.positions[source];
                for (d, q) in out.iter_mut().zip(&ops.positions) {
                    *d = (*q - p).length();
                }
            }
            DistanceSolver::Gps(e, dims) => {
                let p = &e[source][..*dims];
                for (d, q) in out.iter_mut().zip(e) {
                    *d = q[..*dims]
                        .iter()
                        .zip(p)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt();
                }
            }
        }
        if out.iter().any(|d| !d.is_finite()) {
            return Err(Error::numerical(
                "the initial distance is not finite everywhere (is the component connected?)",
            ));
        }
        Ok(())
    }
}

impl<'p> HeatMethod<'p> {
    fn new(ops: &SurfaceOperators, pattern: &'p CholeskyPattern) -> Result<Self> {
        let h = ops.mean_edge_length;
        let t = h * h;
        let trace_l: f64 = ops.half_cot.iter().flatten().map(|c| c.abs()).sum::<f64>();
        let trace_m: f64 = ops.mass.iter().sum();
        let eps = 1e-10 * trace_l.max(f64::MIN_POSITIVE) / trace_m.max(f64::MIN_POSITIVE);
        let mut heat = pattern.new_factor()?;
        let mut poisson = pattern.new_factor()?;
        for v in 0..ops.n {
            heat.values_mut()[pattern.diagonal_slot(v)] = ops.mass[v];
            poisson.values_mut()[pattern.diagonal_slot(v)] = eps * ops.mass[v];
        }
        ops.add_weighted_laplacian(|_| 1.0, t, pattern, heat.values_mut());
        ops.add_weighted_laplacian(|_| 1.0, 1.0, pattern, poisson.values_mut());
        heat.factorize()?;
        poisson.factorize()?;
        Ok(HeatMethod { heat, poisson })
    }

    fn distances(
        &self,
        ops: &SurfaceOperators,
        source: usize,
        out: &mut [f64],
        ws: &mut SolveWorkspace,
    ) {
        // (A + tL) u = δ_p: heat from the source.
        out.iter_mut().for_each(|x| *x = 0.0);
        out[source] = 1.0;
        self.heat.solve_in_place(out, ws);
        // X = −∇u/|∇u| per face; where u is flat to rounding the direction is undefined and
        // the face is left out.
        let field: Vec<DVec3> = (0..ops.faces.len())
            .map(|f| {
                let g = ops.face_gradient(f, out);
                let len = g.length();
                if len > 0.0 && len.is_finite() {
                    -g / len
                } else {
                    DVec3::ZERO
                }
            })
            .collect();
        // L φ = −∇·X (L positive semi-definite: D G = −L). The divergence sums to zero on a
        // closed surface; its mean is removed anyway so that the regularised system has no
        // component along the constants.
        let mut div = vec![0.0; ops.n];
        ops.add_divergence(&field, &mut div);
        let total: f64 = div.iter().sum();
        let mass_total: f64 = ops.mass.iter().sum();
        for (d, m) in div.iter_mut().zip(&ops.mass) {
            *d = -(*d - total * m / mass_total);
        }
        out.copy_from_slice(&div);
        self.poisson.solve_in_place(out, ws);
        let base = out[source];
        out.iter_mut().for_each(|x| *x = (*x - base).max(0.0));
    }
}

/// Rustamov's global point signature: φ_k / √λ_k for the smallest non-zero eigenpairs of the
/// cotangent Laplacian with lumped mass.
fn gps_embedding(
    ops: &SurfaceOperators,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<(Vec<[f64; GPS_EIGENFUNCTIONS]>, usize)> {
    let mut weights = vec![0.0; ops.edges.len()];
    for (f, fe) in ops.face_edge.iter().enumerate() {
        for c in 0..3 {
            weights[fe[c] as usize] += ops.half_cot[f][c];
        }
    }
    let mean_abs = weights.iter().map(|w| w.abs()).sum::<f64>() / weights.len().max(1) as f64;
    let lap = LocalLaplacian {
        n: ops.n,
        edges: ops
            .edges
            .iter()
            .zip(&weights)
            .map(|(&[a, b], &w)| {
                (
                    a,
                    b,
                    w + crate::geometry::laplacian::COTAN_REGULARISATION * mean_abs.max(1e-300),
                )
            })
            .collect(),
        mass: ops.mass.clone(),
    };
    let pairs = smallest_nonzero_eigenpairs(&lap, GPS_EIGENFUNCTIONS, memory_limit, progress)?;
    let dims = pairs.values.len();
    let mut out = vec![[0.0; GPS_EIGENFUNCTIONS]; ops.n];
    for (k, (lambda, v)) in pairs.values.iter().zip(&pairs.vectors).enumerate() {
        let s = 1.0 / lambda.max(f64::MIN_POSITIVE).sqrt();
        for (o, x) in out.iter_mut().zip(v) {
            o[k] = x * s;
        }
    }
    Ok((out, dims))
}
