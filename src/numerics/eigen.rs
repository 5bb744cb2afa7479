//! The smallest non-zero eigenpairs of L u = λ M u for one connected component (L a weighted
//! graph Laplacian, M a positive diagonal mass): the Fiedler pair and the next few, which tell
//! whether λ2 is repeated.
//!
//! Large meshes: Krylov–Schur (thick-restart Lanczos) on the pseudo-inverse T = L⁺M in the
//! M-inner product. L is singular with the constants as kernel, so instead of a shift we ground
//! it: the first vertex is pinned to zero, the remaining block of L is SPD and factorised once
//! by faer's supernodal Cholesky; T y = (solution of the grounded system with right-hand side
//! M y) minus its M-mean. The eigenvalues of T are 1/λ, so λ2, λ3, … are its largest, and they
//! converge in a few dozen solves. Small meshes: a dense symmetric eigendecomposition.
//!
//! Everything runs with `Par::Seq` and a fixed start vector, so results are bit-for-bit the
//! same whatever the thread count.
//!
//! Why one long file: the dense path (small components), the grounded factorisation and the
//! thick-restart Lanczos iteration produce the same eigenpairs and are checked against each
//! other.

use crate::error::{Error, Result};
use crate::geometry::laplacian::LocalLaplacian;
use crate::numerics::sparse_cholesky::{Supernodes, breadth_first_order, zeroed_large};
use crate::progress::Progress;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, factorize_symbolic_cholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Conj, Mat, MatRef, Par, Side};

/// Components up to this many vertices use the dense solver.
pub const DENSE_MAX_VERTICES: usize = 400;
/// Relative residual ‖T v − θ v‖_M / θ below which a Ritz pair has converged.
const RESIDUAL_TOLERANCE: f64 = 1e-9;
const MAX_RESTARTS: usize = 100;

#[derive(Clone, Debug)]
pub struct Eigenpairs {
    /// Ascending λ2 ≤ λ3 ≤ … (the zero eigenvalue of the constants is excluded).
    pub values: Vec<f64>,
    /// One M-normalised vector per value, each of length n.
    pub vectors: Vec<Vec<f64>>,
}

/// Memory the sparse solver will need, known after the symbolic analysis.
pub struct SolverPlan {
    pub factor_bytes: usize,
    pub basis_bytes: usize,
}

/// Computes the `count` smallest non-zero eigenpairs (fewer if n − 1 < count).
/// `memory_limit` bounds the factor plus the Krylov basis, in bytes.
pub fn smallest_nonzero_eigenpairs(
    lap: &LocalLaplacian,
    count: usize,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Eigenpairs> {
    let count = count.min(lap.n.saturating_sub(1));
    if count == 0 {
        return Ok(Eigenpairs {
            values: vec![],
            vectors: vec![],
        });
    }
    if lap.n <= DENSE_MAX_VERTICES {
        let bytes = 3 * lap.n * lap.n * 8;
        if bytes > memory_limit {
            return Err(Error::too_large(format!(
                "the dense eigen solver for a {}-vertex component needs {bytes} bytes, over the memory limit of {memory_limit} bytes",
                lap.n
            )));
        }
        dense_eigenpairs(lap, count)
    } else {
        lanczos_eigenpairs(lap, count, memory_limit, progress)
    }
}

/// Dense reference: eigendecomposition of M^{-1/2} L M^{-1/2}.
pub fn dense_eigenpairs(lap: &LocalLaplacian, count: usize) -> Result<Eigenpairs> {
    let n = lap.n;
    let count = count.min(n.saturating_sub(1));
    let dense = lap.dense();
    let scale: Vec<f64> = lap.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let a = Mat::<f64>::from_fn(n, n, |i, j| dense[i * n + j] * scale[i] * scale[j]);
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let par = Par::Seq;
    let mut mem = MemBuffer::try_new(self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ))
    .map_err(|_| Error::too_large("cannot allocate the dense eigen solver's workspace"))?;
    self_adjoint_evd(
        a.as_ref(),
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| Error::numerical(format!("dense eigen solver did not converge: {e:?}")))?;
    let mut pairs = Eigenpairs {
        values: vec![],
        vectors: vec![],
    };
    for c in 1..=count {
        pairs.values.push(s[c].max(0.0));
        pairs
            .vectors
            .push((0..n).map(|i| u[(i, c)] * scale[i]).collect());
    }
    finish(lap, &mut pairs);
    Ok(pairs)
}

/// Makes each vector M-orthogonal to the constants, M-normalised, with a deterministic sign:
/// the vertex of smallest index where the vector is not (nearly) zero gets a negative value,
/// so segment 0 tends to hold the first vertices of the input.
fn finish(lap: &LocalLaplacian, pairs: &mut Eigenpairs) {
    for v in &mut pairs.vectors {
        remove_mean(v, &lap.mass);
        let norm = m_dot(v, v, &lap.mass).sqrt();
        if norm > 0.0 {
            v.iter_mut().for_each(|x| *x /= norm);
        }
        let max = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if let Some(first) = v.iter().find(|x| x.abs() > 1e-3 * max)
            && *first > 0.0
        {
            v.iter_mut().for_each(|x| *x = -*x);
        }
    }
}

fn m_dot(a: &[f64], b: &[f64], m: &[f64]) -> f64 {
    a.iter().zip(b).zip(m).map(|((x, y), w)| x * y * w).sum()
}

fn remove_mean(v: &mut [f64], m: &[f64]) {
    let total: f64 = m.iter().sum();
    let weighted: f64 = v.iter().zip(m).map(|(x, w)| x * w).sum();
    let mean = weighted / total;
    v.iter_mut().for_each(|x| *x -= mean);
}

/// The grounded Laplacian (vertex 0 removed) in lower-triangular CSC, factorised.
struct GroundedCholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    n: usize,
    /// The numbering the matrix was built in: `order[k]` is the grounded index (vertex − 1)
    /// of its row and column k.
    order: Vec<usize>,
    stack: MemBuffer,
    /// The supernodal layout, when faer chose it: our own single-vector triangular solves over
    /// it read the factor once per sweep (faer's are tuned for many right-hand sides and were
    /// 2.4× slower here for one).
    supernodes: Option<Supernodes>,
    work: Vec<f64>,
}

impl GroundedCholesky {
    fn new(lap: &LocalLaplacian, memory_limit: usize, basis_bytes: usize) -> Result<Self> {
        let n = lap.n - 1; // vertex 0 is grounded
        let degrees = lap.degrees();
        // Adjacency of the grounded graph, vertex v + 1 of the component as v.
        let mut xadj = vec![0usize; n + 1];
        for &(i, j, _) in &lap.edges {
            if i > 0 && j > 0 && i != j {
                xadj[i as usize] += 1;
                xadj[j as usize] += 1;
            }
        }
        for v in 0..n {
            xadj[v + 1] += xadj[v];
        }
        let mut adjncy = zeroed_large(xadj[n], 0u32, "grounded graph")?;
        let mut weight = zeroed_large(xadj[n], 0.0f64, "grounded graph")?;
        let mut fill: Vec<usize> = xadj[..n].to_vec();
        for &(i, j, w) in &lap.edges {
            if i > 0 && j > 0 && i != j {
                let (a, b) = (i as usize - 1, j as usize - 1);
                (adjncy[fill[a]], weight[fill[a]]) = (b as u32, w);
                fill[a] += 1;
                (adjncy[fill[b]], weight[fill[b]]) = (a as u32, w);
                fill[b] += 1;
            }
        }
        let order = breadth_first_order(&xadj, &adjncy);
        let mut new_of = vec![0u32; n];
        for (k, &v) in order.iter().enumerate() {
            new_of[v] = k as u32;
        }
        // Lower-triangular CSC in that numbering: for each column, the diagonal, then the rows
        // below it ascending. Rows are visited in ascending order and each entry appended to
        // its column, so no column needs sorting.
        let mut col_ptr = vec![1usize; n + 1];
        col_ptr[n] = 0;
        for (r, &v) in order.iter().enumerate() {
            for &u in &adjncy[xadj[v]..xadj[v + 1]] {
                let c = new_of[u as usize] as usize;
                if c < r {
                    col_ptr[c] += 1;
                }
            }
        }
        let mut total = 0;
        for count in &mut col_ptr {
            (*count, total) = (total, total + *count);
        }
        let nnz = col_ptr[n];
        let mut row_idx = zeroed_large(nnz, 0usize, "Laplacian indices")?;
        let mut values = zeroed_large(nnz, 0.0f64, "Laplacian values")?;
        let mut fill: Vec<usize> = col_ptr[..n].to_vec();
        for (r, &v) in order.iter().enumerate() {
            (row_idx[fill[r]], values[fill[r]]) = (r, degrees[v + 1]);
            fill[r] += 1;
            for e in xadj[v]..xadj[v + 1] {
                let c = new_of[adjncy[e] as usize] as usize;
                if c < r {
                    (row_idx[fill[c]], values[fill[c]]) = (r, -weight[e]);
                    fill[c] += 1;
                }
            }
        }
        drop((adjncy, weight, new_of));
        let symbolic_view = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let a = SparseColMatRef::new(symbolic_view, &values);
        let symbolic = factorize_symbolic_cholesky(
            symbolic_view,
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(|e| Error::too_large(format!("symbolic Cholesky analysis failed: {e:?}")))?;
        let factor_bytes = symbolic.len_val().saturating_mul(8);
        if factor_bytes.saturating_add(basis_bytes) > memory_limit {
            return Err(Error::too_large(format!(
                "the Cholesky factor of a {}-vertex component needs {} bytes (plus {} bytes of Krylov basis: {} bytes), over the memory limit of {} bytes",
                lap.n,
                factor_bytes,
                basis_bytes,
                factor_bytes.saturating_add(basis_bytes),
                memory_limit
            )));
        }
        let mut l_values = zeroed_large(symbolic.len_val(), 0.0f64, "Cholesky factor")?;
        let par = Par::Seq;
        let req = symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(8, par));
        let mut stack = MemBuffer::try_new(req)
            .map_err(|_| Error::too_large("cannot allocate the Cholesky workspace"))?;
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut l_values,
                a,
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut stack),
                Default::default(),
            )
            .map_err(|e| {
                Error::numerical(format!(
                    "the grounded Laplacian is not positive definite ({e:?}): the weights are not those of a connected graph"
                ))
            })?;
        let supernodes = Supernodes::extract(&symbolic, &order);
        Ok(GroundedCholesky {
            symbolic,
            values: l_values,
            n,
            order,
            stack,
            supernodes,
            work: vec![0.0; n],
        })
    }

    /// Each column x of `rhs` (summing to zero) becomes a solution of L x = rhs with
    /// x[0] = 0: row 0 is the grounded vertex (the caller removes the mean).
    fn solve_block(&mut self, rhs: &mut Mat<f64>) {
        let llt = LltRef::new(&self.symbolic, &self.values);
        for c in 0..rhs.ncols() {
            rhs[(0, c)] = 0.0;
        }
        let n = self.n;
        if let Some(sn) = &self.supernodes {
            let mut y = vec![0.0; n];
            for c in 0..rhs.ncols() {
                let x = &mut rhs.col_as_slice_mut(c)[1..];
                for (yi, &p) in y.iter_mut().zip(&sn.perm_fwd) {
                    *yi = x[p];
                }
                sn.solve(&self.values, &mut y, &mut self.work);
                for (&yi, &p) in y.iter().zip(&sn.perm_fwd) {
                    x[p] = yi;
                }
            }
            return;
        }
        let mut y = Mat::<f64>::from_fn(n, rhs.ncols(), |k, c| rhs[(1 + self.order[k], c)]);
        llt.solve_in_place_with_conj(
            Conj::No,
            y.as_mut(),
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
        for c in 0..rhs.ncols() {
            for (k, &v) in self.order.iter().enumerate() {
                rhs[(1 + v, c)] = y[(k, c)];
            }
        }
    }
}

/// Deterministic pseudo-random vector (splitmix64 of index and seed).
pub(crate) fn pseudo_random_vector(n: usize, seed: u64) -> Vec<f64> {
    (0..n as u64)
        .map(|i| {
            let mut z = i
                .wrapping_add(seed.wrapping_mul(0xD1B5_4A32_D192_ED03))
                .wrapping_add(0x9E37_79B9_7F4A_7C15);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// Vectors solved for at once. The code handles blocks, but measured on 48k–107k-vertex
/// meshes a block of 4 (one factor read per 4 solves) needed 44 solves where single vectors
/// converge in 15–18, and faer's 4-column solve cost 2× a single one: 1 is fastest.
const BLOCK: usize = 1;

/// Krylov basis V (M-orthonormal columns), column-major in one large buffer.
struct Basis {
    v: Vec<f64>,
    n: usize,
    mass: Vec<f64>,
}

/// Rows per block of the fused Gram–Schmidt sweep: the block of V stays in L2 between its
/// two uses.
const GS_ROWS: usize = 512;

impl Basis {
    fn col(&self, j: usize) -> &[f64] {
        &self.v[j * self.n..(j + 1) * self.n]
    }

    /// Columns 0..k as a matrix.
    fn first(&self, k: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.v[..k * self.n], self.n, k)
    }

    fn set(&mut self, j: usize, x: &[f64]) {
        self.v[j * self.n..(j + 1) * self.n].copy_from_slice(x);
    }

    /// Removes from the columns of `w` their components along basis columns 0..k, returning
    /// the coefficients (k × w.ncols()). Classical Gram–Schmidt with reorthogonalisation,
    /// arranged so that V (n × k, far larger than the caches) is read twice per column of w:
    /// a local pass against the newest two basis vectors takes out the bulk (the Lanczos
    /// recurrence), a full pass c = VᵀMw follows, and the sweep that subtracts Vc, block of
    /// rows by block, also measures what is left, c' = VᵀMw. A third read, subtracting Vc',
    /// happens only if c' is above 1e-13 of w (it is ~1e-17 on the benchmark meshes; a
    /// restart or a loss of orthogonality would show here).
    fn orthogonalise(&self, w: &mut Mat<f64>, k: usize) -> Mat<f64> {
        let mut total = Mat::<f64>::zeros(k, w.ncols());
        if k == 0 {
            return total;
        }
        let n = w.nrows();
        let mass = &self.mass;
        let basis = self.first(k);
        for c in 0..w.ncols() {
            let x = w.col_as_slice_mut(c);
            for j in k.saturating_sub(2)..k {
                let vj = self.col(j);
                let d = m_dot4(vj, x, mass);
                x.iter_mut().zip(vj).for_each(|(xi, vi)| *xi -= d * vi);
                total[(j, c)] += d;
            }
            let mx = Mat::<f64>::from_fn(n, 1, |i, _| x[i] * mass[i]);
            let mut coef = Mat::<f64>::zeros(k, 1);
            matmul(
                coef.as_mut(),
                Accum::Replace,
                basis.transpose(),
                mx.as_ref(),
                1.0,
                Par::Seq,
            );
            let mut rest = vec![0.0f64; k];
            for start in (0..n).step_by(GS_ROWS) {
                let end = (start + GS_ROWS).min(n);
                let xb = &mut x[start..end];
                for j in 0..k {
                    let d = coef[(j, 0)];
                    let vb = &self.col(j)[start..end];
                    xb.iter_mut().zip(vb).for_each(|(xi, vi)| *xi -= d * vi);
                }
                for (j, r) in rest.iter_mut().enumerate() {
                    *r += m_dot4(&self.col(j)[start..end], xb, &mass[start..end]);
                }
            }
            for j in 0..k {
                total[(j, c)] += coef[(j, 0)];
            }
            let rest_norm = rest.iter().map(|r| r * r).sum::<f64>().sqrt();
            if rest_norm > 1e-13 * m_dot4(x, x, mass).sqrt() {
                let rest_col = Mat::<f64>::from_fn(k, 1, |j, _| rest[j]);
                let mut xm = Mat::<f64>::from_fn(n, 1, |i, _| x[i]);
                matmul(
                    xm.as_mut(),
                    Accum::Add,
                    basis,
                    rest_col.as_ref(),
                    -1.0,
                    Par::Seq,
                );
                x.copy_from_slice(xm.col_as_slice(0));
                for j in 0..k {
                    total[(j, c)] += rest[j];
                }
            }
        }
        total
    }

    fn m_norm(&self, w: &Mat<f64>, c: usize) -> f64 {
        let x = w.col_as_slice(c);
        m_dot4(x, x, &self.mass).sqrt()
    }
}

/// Σ a·b·m with four fixed accumulators: vectorisable, and the same order on every run.
fn m_dot4(a: &[f64], b: &[f64], m: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb, cm) = (a.chunks_exact(4), b.chunks_exact(4), m.chunks_exact(4));
    let (ra, rb, rm) = (ca.remainder(), cb.remainder(), cm.remainder());
    for ((x, y), w) in ca.zip(cb).zip(cm) {
        for k in 0..4 {
            acc[k] += x[k] * y[k] * w[k];
        }
    }
    let mut tail = 0.0;
    for ((x, y), w) in ra.iter().zip(rb).zip(rm) {
        tail += x * y * w;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Orthonormalises the block `w` against the basis columns 0..k and within itself, stores it
/// as columns k..k+b, and returns the b × b upper-triangular coupling R (zero columns where a
/// direction was lost and replaced by a fresh pseudo-random one).
fn append_block(basis: &mut Basis, w: &mut Mat<f64>, k: usize, seed: &mut u64) -> Mat<f64> {
    let b = w.ncols();
    let n = w.nrows();
    let mut r = Mat::<f64>::zeros(b, b);
    for c in 0..b {
        let before = basis.m_norm(w, c);
        for _ in 0..2 {
            for p in 0..c {
                let dot: f64 = (0..n)
                    .map(|i| basis.col(k + p)[i] * basis.mass[i] * w[(i, c)])
                    .sum();
                r[(p, c)] += dot;
                for i in 0..n {
                    w[(i, c)] -= dot * basis.col(k + p)[i];
                }
            }
        }
        let mut norm = basis.m_norm(w, c);
        if norm <= 1e-10 * before.max(f64::MIN_POSITIVE) || norm == 0.0 {
            // The block lost rank (an invariant subspace): continue with a fresh direction.
            for p in 0..c {
                r[(p, c)] = 0.0;
            }
            *seed += 1;
            let mut x = Mat::<f64>::from_fn(n, 1, |i, _| 0.0 * i as f64);
            let fresh = pseudo_random_vector(n, *seed);
            for i in 0..n {
                x[(i, 0)] = fresh[i];
            }
            remove_mean_col(&mut x, &basis.mass);
            basis.orthogonalise(&mut x, k + c);
            norm = basis.m_norm(&x, 0);
            for i in 0..n {
                w[(i, c)] = x[(i, 0)];
            }
            r[(c, c)] = 0.0;
        } else {
            r[(c, c)] = norm;
        }
        let col: Vec<f64> = (0..n).map(|i| w[(i, c)] / norm).collect();
        basis.set(k + c, &col);
    }
    r
}

fn remove_mean_col(x: &mut Mat<f64>, mass: &[f64]) {
    let total: f64 = mass.iter().sum();
    for c in 0..x.ncols() {
        let mean = (0..x.nrows()).map(|i| x[(i, c)] * mass[i]).sum::<f64>() / total;
        for i in 0..x.nrows() {
            x[(i, c)] -= mean;
        }
    }
}

/// Dimension of the projected problem for `count` wanted pairs (a multiple of the block).
fn subspace_size(count: usize) -> usize {
    (4 * count + 12).div_ceil(BLOCK) * BLOCK
}

fn lanczos_eigenpairs(
    lap: &LocalLaplacian,
    count: usize,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Eigenpairs> {
    let n = lap.n;
    let b = BLOCK;
    let m = subspace_size(count);
    let tol = RESIDUAL_TOLERANCE;
    if m + b >= n {
        return dense_eigenpairs(lap, count);
    }
    // V, the block being built and its start, and two work columns of Gram–Schmidt.
    let basis_bytes = n.saturating_mul(m + 3 * b + 2).saturating_mul(8);
    // The basis alone is known before anything is built: refuse before the matrix.
    if basis_bytes > memory_limit {
        return Err(Error::too_large(format!(
            "the Krylov basis of a {n}-vertex component needs {basis_bytes} bytes (plus the Cholesky factor), over the memory limit of {memory_limit} bytes"
        )));
    }
    progress.report(0.0, "factorize")?;
    // The basis's pages are first touched (zeroed) on a second core while this one orders and
    // factorises: zeros whatever the timing, so the result does not depend on it (100k
    // vertices: 21 MB; the 100k bench median went from 0.503 to 0.455 s with it).
    let (chol, basis_values) = std::thread::scope(|scope| {
        let basis = scope.spawn(|| zeroed_large(n * (m + b), 0.0, "Krylov basis"));
        let chol = GroundedCholesky::new(lap, memory_limit, basis_bytes);
        let basis = basis
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (chol, basis)
    });
    let mut chol = chol?;
    let basis_values = basis_values?;
    let mass = &lap.mass;
    let total_mass: f64 = mass.iter().sum();

    // T Y = L⁺ (M Y), each column with its M-mean removed: self-adjoint in the M-inner product.
    let mut apply = |basis: &Basis, first: usize, out: &mut Mat<f64>| {
        for c in 0..b {
            let x = out.col_as_slice_mut(c);
            let mut sum = 0.0;
            for ((xi, &vi), &mi) in x.iter_mut().zip(basis.col(first + c)).zip(mass) {
                *xi = vi * mi;
                sum += *xi;
            }
            // Round-off leaves a tiny non-zero sum; fold it into the grounded row.
            x[0] -= sum;
        }
        chol.solve_block(out);
        for c in 0..b {
            let x = out.col_as_slice_mut(c);
            let mean = x.iter().zip(mass).map(|(xi, mi)| xi * mi).sum::<f64>() / total_mass;
            x.iter_mut().for_each(|xi| *xi -= mean);
        }
    };

    let mut basis = Basis {
        v: basis_values,
        n,
        mass: mass.clone(),
    };
    let mut seed = 0u64;
    let mut start = Mat::<f64>::zeros(n, b);
    for c in 0..b {
        seed += 1;
        let x = pseudo_random_vector(n, seed);
        for i in 0..n {
            start[(i, c)] = x[i];
        }
    }
    remove_mean_col(&mut start, mass);
    append_block(&mut basis, &mut start, 0, &mut seed);

    // Projected matrix H = Vᵀ M T V; only its upper triangle (Gram–Schmidt coefficients of
    // column j against basis vectors i ≤ j) is read, then mirrored.
    let mut h = Mat::<f64>::zeros(m + b, m);
    let mut w = Mat::<f64>::zeros(n, b);
    let mut k = 0usize; // columns of V whose images T v are in H
    let mut solves = 0usize;
    let mut restarts = 0usize;
    loop {
        apply(&basis, k, &mut w);
        solves += b;
        let c = basis.orthogonalise(&mut w, k + b);
        for i in 0..k + b {
            for j in 0..b {
                h[(i, k + j)] = c[(i, j)];
            }
        }
        let r = append_block(&mut basis, &mut w, k + b, &mut seed);
        k += b;
        progress.report(
            (solves as f32 / (solves as f32 + 2.0 * m as f32)).min(0.95),
            "lanczos",
        )?;
        if k < count + b {
            continue;
        }

        let hk = Mat::<f64>::from_fn(k, k, |i, j| if i <= j { h[(i, j)] } else { h[(j, i)] });
        let (theta, s) = symmetric_eigen(&hk)?;
        // Residual of Ritz pair (θ, V s): ‖R s_last‖ with s_last the last block of s.
        let residual = |col: usize| -> f64 {
            (0..b)
                .map(|row| {
                    (row..b)
                        .map(|q| r[(row, q)] * s[(k - b + q, col)])
                        .sum::<f64>()
                        .powi(2)
                })
                .sum::<f64>()
                .sqrt()
        };
        let wanted: Vec<usize> = (0..k).rev().take(count).collect(); // largest θ first
        let converged = wanted
            .iter()
            .all(|&col| residual(col) <= tol * theta[col].abs());
        if converged {
            let mut pairs = Eigenpairs {
                values: wanted.iter().map(|&col| 1.0 / theta[col]).collect(),
                vectors: ritz_vectors(&basis, k, &s, &wanted),
            };
            finish(lap, &mut pairs);
            return Ok(pairs);
        }
        if k + b <= m {
            continue;
        }
        if restarts == MAX_RESTARTS {
            return Err(Error::numerical(format!(
                "the eigen solver did not converge in {solves} solves on a {n}-vertex component"
            )));
        }
        // Thick restart (Krylov–Schur): keep the best Ritz vectors, then the residual block.
        restarts += 1;
        let keep = (count + (m - count) / 2).min(m - b);
        let order: Vec<usize> = (0..k).rev().take(keep).collect();
        let kept = ritz_vectors(&basis, k, &s, &order);
        let residual_block: Vec<Vec<f64>> = (0..b).map(|c| basis.col(k + c).to_vec()).collect();
        h.fill(0.0);
        for (q, &col) in order.iter().enumerate() {
            h[(q, q)] = theta[col];
            basis.set(q, &kept[q]);
        }
        for (c, x) in residual_block.iter().enumerate() {
            basis.set(keep + c, x);
        }
        k = keep;
    }
}

/// The Ritz vectors V s for the given columns of s, in one product (V is read once).
fn ritz_vectors(basis: &Basis, k: usize, s: &Mat<f64>, cols: &[usize]) -> Vec<Vec<f64>> {
    let picked = Mat::<f64>::from_fn(k, cols.len(), |i, j| s[(i, cols[j])]);
    let mut out = Mat::<f64>::zeros(basis.n, cols.len());
    matmul(
        out.as_mut(),
        Accum::Replace,
        basis.first(k),
        picked.as_ref(),
        1.0,
        Par::Seq,
    );
    (0..cols.len())
        .map(|j| out.col_as_slice(j).to_vec())
        .collect()
}

/// Ascending eigenvalues and eigenvectors (columns) of a small dense symmetric matrix.
pub(crate) fn symmetric_eigen(a: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let mut mem = MemBuffer::new(self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        Par::Seq,
        Default::default(),
    ));
    self_adjoint_evd(
        a.as_ref(),
        s.as_mut(),
        Some(u.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| Error::numerical(format!("projected eigenproblem did not converge: {e:?}")))?;
    Ok(((0..n).map(|i| s[i]).collect(), u))
}
