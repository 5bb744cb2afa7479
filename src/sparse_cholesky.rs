//! Sparse Cholesky factorisation of SPD matrices whose pattern is a mesh graph (diagonal plus
//! one entry per edge): faer's supernodal symbolic analysis done once, numeric factorisations
//! and single-vector triangular solves as often as the values change. The eigen solver factors
//! one grounded Laplacian; the GCF flow (eq. 3.9) factors a new matrix on the same pattern at
//! every time step of every source, so the pattern, its ordering and the symbolic analysis are
//! built once and shared (read-only) by the worker threads.

use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};

/// Per supernode: first column, column count, offset of its column-major value block (rows:
/// the diagonal block, then `pattern`), and its below-diagonal row pattern; `perm_fwd[i]` is
/// the grounded index of factor row i.
pub(crate) struct Supernodes {
    pub(crate) start: Vec<usize>,
    pub(crate) ncols: Vec<usize>,
    pub(crate) value_offset: Vec<usize>,
    pub(crate) pattern_offset: Vec<usize>,
    pub(crate) pattern: Vec<u32>,
    pub(crate) perm_fwd: Vec<usize>,
}

impl Supernodes {
    pub(crate) fn extract(
        symbolic: &SymbolicCholesky<usize>,
        order: &[usize],
    ) -> Option<Supernodes> {
        use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            return None;
        };
        let ns = sn.n_supernodes();
        let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
        let mut out = Supernodes {
            start: Vec::with_capacity(ns),
            ncols: Vec::with_capacity(ns),
            value_offset: Vec::with_capacity(ns),
            pattern_offset: Vec::with_capacity(ns + 1),
            pattern: Vec::new(),
            perm_fwd: match symbolic.perm() {
                Some(p) => p.arrays().0.iter().map(|&k| order[k]).collect(),
                None => order.to_vec(),
            },
        };
        for s in 0..ns {
            out.start.push(begin[s]);
            out.ncols.push(end[s] - begin[s]);
            out.value_offset.push(sn.col_ptr_for_val()[s]);
            out.pattern_offset.push(out.pattern.len());
            out.pattern
                .extend(sn.supernode(s).pattern().iter().map(|&r| r as u32));
        }
        out.pattern_offset.push(out.pattern.len());
        Some(out)
    }

    /// Solves L Lᵀ y = P x in place on the permuted vector `y` (y = P x on entry). With AVX2
    /// the same code is compiled for 4-wide vectors (measured on a loaded machine, same
    /// process: 1.6 → 0.75–1.0 ms a solve at 11k vertices); no fused multiply-add and no
    /// reordering, so both paths give the same bits.
    /// (A factor rounded to f32, tried as the flow's preconditioner, was no faster: the sweeps
    /// are bound by their short loops, not by memory traffic.)
    pub(crate) fn solve(&self, values: &[f64], y: &mut [f64], tmp: &mut Vec<f64>) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            unsafe { self.solve_avx2(values, y, tmp) };
            return;
        }
        self.solve_portable(values, y, tmp);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_avx2(&self, values: &[f64], y: &mut [f64], tmp: &mut Vec<f64>) {
        self.solve_portable(values, y, tmp);
    }

    #[inline(always)]
    fn solve_portable(&self, values: &[f64], y: &mut [f64], tmp: &mut Vec<f64>) {
        let ns = self.start.len();
        // Forward: L z = y.
        for s in 0..ns {
            let (start, nc) = (self.start[s], self.ncols[s]);
            let pat = &self.pattern[self.pattern_offset[s]..self.pattern_offset[s + 1]];
            let nr = nc + pat.len();
            let block = &values[self.value_offset[s]..self.value_offset[s] + nr * nc];
            if nc == 1 {
                // Most supernodes of a mesh are single columns (1884 of 3315 at 11k vertices):
                // update y directly, the same arithmetic without the buffer.
                let xj = y[start] / block[0];
                y[start] = xj;
                for (&r, l) in pat.iter().zip(&block[1..]) {
                    y[r as usize] -= l * xj;
                }
                continue;
            }
            tmp.clear();
            tmp.resize(pat.len(), 0.0);
            for j in 0..nc {
                let col = &block[j * nr..(j + 1) * nr];
                let xj = y[start + j] / col[j];
                y[start + j] = xj;
                for i in j + 1..nc {
                    y[start + i] -= col[i] * xj;
                }
                for (t, l) in tmp.iter_mut().zip(&col[nc..]) {
                    *t += l * xj;
                }
            }
            for (&r, t) in pat.iter().zip(tmp.iter()) {
                y[r as usize] -= t;
            }
        }
        // Backward: Lᵀ y = z. The sweep runs down through memory, in short blocks the hardware
        // prefetcher does not follow: the next block is prefetched by hand, and each block's
        // below-diagonal products (all of its data but the small triangle) are taken in
        // ascending order first. 6 % faster, the same arithmetic.
        let mut dots = Vec::new();
        for s in (0..ns).rev() {
            let (start, nc) = (self.start[s], self.ncols[s]);
            let pat = &self.pattern[self.pattern_offset[s]..self.pattern_offset[s + 1]];
            let nr = nc + pat.len();
            let block = &values[self.value_offset[s]..self.value_offset[s] + nr * nc];
            if s > 0 {
                prefetch(&values[self.value_offset[s - 1]..self.value_offset[s]]);
            }
            tmp.clear();
            tmp.extend(pat.iter().map(|&r| y[r as usize]));
            dots.clear();
            dots.extend((0..nc).map(|j| dot4(&block[j * nr + nc..(j + 1) * nr], tmp)));
            for j in (0..nc).rev() {
                let col = &block[j * nr..j * nr + nc];
                let mut sum = y[start + j] - dots[j];
                for i in j + 1..nc {
                    sum -= col[i] * y[start + i];
                }
                y[start + j] = sum / col[j];
            }
        }
    }
}

/// Asks for `data` to be brought into cache (a hint: no effect on results).
#[inline]
pub(crate) fn prefetch(data: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    for line in data.chunks(8) {
        // SAFETY: prefetching is a hint that never faults, and the address is in bounds.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                line.as_ptr() as *const i8
            )
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = data;
}

/// Dot product with four fixed accumulators: vectorisable, and the same order on every run.
#[inline(always)]
pub(crate) fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// A zeroed vector for a large buffer, asking Linux for 2 MB pages (transparent huge pages,
/// which are granted on request in the usual `madvise` mode): every solve allocates and first
/// writes some 100 MB, and taking that in 4 kB page faults cost 45 ms of the 0.63 s on the
/// 107k-vertex benchmark mesh.
pub(crate) fn zeroed_large<T: Copy>(len: usize, zero: T, what: &str) -> Result<Vec<T>> {
    let size = std::mem::size_of::<T>();
    let mut v: Vec<T> = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        Error::too_large(format!(
            "cannot allocate {what}: {len} elements of {size} bytes"
        ))
    })?;
    #[cfg(target_os = "linux")]
    if len * size >= 4 << 20 {
        // madvise wants a page-aligned start; at this size the allocator maps the buffer on
        // its own, so the page holding its header is part of the same mapping.
        // SAFETY: sysconf has no preconditions.
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(1) as usize;
        let start = v.as_mut_ptr() as usize / page * page;
        let end = v.as_mut_ptr() as usize + len * size;
        // SAFETY: only advice about memory the vector owns (contents are unaffected); a
        // refusal is harmless.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
    v.resize(len, zero);
    Ok(v)
}

/// A breadth-first numbering of a graph, component by component: `order[new] = old`. faer's
/// AMD takes about a third less time on a matrix numbered so than on a mesh's own numbering
/// (its element lists stay in cache), and finds a slightly better ordering (3 % fewer
/// flops on the 107k-vertex benchmark mesh).
pub(crate) fn breadth_first_order(xadj: &[usize], adjncy: &[u32]) -> Vec<usize> {
    let n = xadj.len() - 1;
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    for root in 0..n {
        if seen[root] {
            continue;
        }
        seen[root] = true;
        let mut head = order.len();
        order.push(root);
        while head < order.len() {
            let v = order[head];
            head += 1;
            for &u in &adjncy[xadj[v]..xadj[v + 1]] {
                if !seen[u as usize] {
                    seen[u as usize] = true;
                    order.push(u as usize);
                }
            }
        }
    }
    order
}

/// The lower-triangular CSC pattern of "diagonal + one entry per edge" in a breadth-first
/// numbering, its symbolic factorisation, and where each vertex's and edge's value goes.
pub struct CholeskyPattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// `order[k]` is the vertex of row and column k.
    order: Vec<usize>,
    diagonal_slot: Vec<usize>,
    edge_slot: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    supernodes: Option<Supernodes>,
}

impl CholeskyPattern {
    /// `edges` are (a, b) with a != b, each pair once, vertices < n.
    pub fn new(n: usize, edges: &[[u32; 2]], memory_limit: usize) -> Result<CholeskyPattern> {
        let mut xadj = vec![0usize; n + 1];
        for &[a, b] in edges {
            xadj[a as usize] += 1;
            xadj[b as usize] += 1;
        }
        let mut total = 0;
        for x in xadj.iter_mut() {
            (*x, total) = (total, total + *x);
        }
        let mut adjncy = zeroed_large(total, 0u32, "graph adjacency")?;
        let mut adj_edge = zeroed_large(total, 0u32, "graph adjacency")?;
        let mut fill: Vec<usize> = xadj[..n].to_vec();
        for (e, &[a, b]) in edges.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            (adjncy[fill[a]], adj_edge[fill[a]]) = (b as u32, e as u32);
            fill[a] += 1;
            (adjncy[fill[b]], adj_edge[fill[b]]) = (a as u32, e as u32);
            fill[b] += 1;
        }
        let order = breadth_first_order(&xadj, &adjncy);
        let mut new_of = vec![0usize; n];
        for (k, &v) in order.iter().enumerate() {
            new_of[v] = k;
        }
        // Column c holds its diagonal, then the rows r > c of its neighbours, ascending:
        // rows are visited in ascending order and each entry appended to its column.
        let mut col_ptr = vec![1usize; n + 1];
        col_ptr[n] = 0;
        for (r, &v) in order.iter().enumerate() {
            for &u in &adjncy[xadj[v]..xadj[v + 1]] {
                let c = new_of[u as usize];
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
        let mut row_idx = zeroed_large(nnz, 0usize, "matrix indices")?;
        let mut diagonal_slot = vec![0usize; n];
        let mut edge_slot = vec![0usize; edges.len()];
        let mut fill: Vec<usize> = col_ptr[..n].to_vec();
        for (r, &v) in order.iter().enumerate() {
            row_idx[fill[r]] = r;
            diagonal_slot[v] = fill[r];
            fill[r] += 1;
            for k in xadj[v]..xadj[v + 1] {
                let c = new_of[adjncy[k] as usize];
                if c < r {
                    row_idx[fill[c]] = r;
                    edge_slot[adj_edge[k] as usize] = fill[c];
                    fill[c] += 1;
                }
            }
        }
        let view = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        // Supernodal always: on thin meshes (tubes) faer's heuristic picks its simplicial
        // factorisation, measured 5× slower per numeric factorisation here.
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(view, Side::Lower, Default::default(), params)
            .map_err(|e| {
            Error::too_large(format!("symbolic Cholesky analysis failed: {e:?}"))
        })?;
        let factor_bytes = symbolic.len_val().saturating_mul(8);
        if factor_bytes > memory_limit {
            return Err(Error::too_large(format!(
                "the Cholesky factor of a {n}-vertex component needs {factor_bytes} bytes, over the memory limit of {memory_limit} bytes"
            )));
        }
        let supernodes = Supernodes::extract(&symbolic, &order);
        Ok(CholeskyPattern {
            n,
            col_ptr,
            row_idx,
            order,
            diagonal_slot,
            edge_slot,
            symbolic,
            supernodes,
        })
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Bytes one numeric factor (plus the matrix values) takes.
    pub fn factor_bytes(&self) -> usize {
        (self.symbolic.len_val() + self.row_idx.len()) * 8
    }

    /// Slot of vertex v's diagonal entry in the value array.
    #[inline]
    pub fn diagonal_slot(&self, v: usize) -> usize {
        self.diagonal_slot[v]
    }

    /// Slot of edge e's off-diagonal entry in the value array.
    #[inline]
    pub fn edge_slot(&self, e: usize) -> usize {
        self.edge_slot[e]
    }

    /// A numeric factor for this pattern, with the matrix values zeroed.
    pub fn new_factor(&self) -> Result<CholeskyFactor<'_>> {
        let par = Par::Seq;
        let req = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(self.symbolic.solve_in_place_scratch::<f64>(1, par));
        Ok(CholeskyFactor {
            pattern: self,
            values: zeroed_large(self.row_idx.len(), 0.0, "matrix values")?,
            factor: zeroed_large(self.symbolic.len_val(), 0.0, "Cholesky factor")?,
            stack: MemBuffer::try_new(req)
                .map_err(|_| Error::too_large("cannot allocate the Cholesky workspace"))?,
        })
    }

    /// Scratch space for solves with any factor of this pattern (one per thread).
    pub fn new_workspace(&self) -> Result<SolveWorkspace> {
        let req = self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        Ok(SolveWorkspace {
            permuted: vec![0.0; self.n],
            tmp: Vec::new(),
            stack: MemBuffer::try_new(req)
                .map_err(|_| Error::too_large("cannot allocate the solve workspace"))?,
        })
    }
}

/// Per-thread scratch of `CholeskyFactor::solve_in_place`.
pub struct SolveWorkspace {
    permuted: Vec<f64>,
    tmp: Vec<f64>,
    stack: MemBuffer,
}

/// One numeric factorisation on a shared pattern (one per worker thread).
pub struct CholeskyFactor<'p> {
    pattern: &'p CholeskyPattern,
    values: Vec<f64>,
    factor: Vec<f64>,
    stack: MemBuffer,
}

impl CholeskyFactor<'_> {
    /// The matrix values, indexed by `diagonal_slot` and `edge_slot`; the caller fills them
    /// before `factorize`.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    pub fn factorize(&mut self) -> Result<()> {
        let p = self.pattern;
        let view = SymbolicSparseColMatRef::new_checked(p.n, p.n, &p.col_ptr, None, &p.row_idx);
        let a = SparseColMatRef::new(view, &self.values);
        p.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.stack),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|e| Error::numerical(format!("the matrix is not positive definite ({e:?})")))
    }

    /// y = A x with the current `values` (not the factor), x and y in vertex numbering.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let p = self.pattern;
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..p.n {
            let vj = p.order[j];
            let xj = x[vj];
            let mut acc = 0.0;
            for s in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[s];
                let a = self.values[s];
                let vi = p.order[i];
                if i == j {
                    acc += a * xj;
                } else {
                    acc += a * x[vi];
                    y[vi] += a * xj;
                }
            }
            y[vj] += acc;
        }
    }

    fn permuted_solve(
        &self,
        sn: &Supernodes,
        values: &[f64],
        x: &mut [f64],
        ws: &mut SolveWorkspace,
    ) {
        for (yi, &v) in ws.permuted.iter_mut().zip(&sn.perm_fwd) {
            *yi = x[v];
        }
        sn.solve(values, &mut ws.permuted, &mut ws.tmp);
        for (&yi, &v) in ws.permuted.iter().zip(&sn.perm_fwd) {
            x[v] = yi;
        }
    }

    /// x ← A⁻¹ x, x in vertex numbering, with the last factorisation.
    pub fn solve_in_place(&self, x: &mut [f64], ws: &mut SolveWorkspace) {
        let p = self.pattern;
        if let Some(sn) = &p.supernodes {
            self.permuted_solve(sn, &self.factor, x, ws);
            return;
        }
        let llt = LltRef::new(&p.symbolic, &self.factor);
        let mut y = Mat::<f64>::from_fn(p.n, 1, |k, _| x[p.order[k]]);
        llt.solve_in_place_with_conj(Conj::No, y.as_mut(), Par::Seq, MemStack::new(&mut ws.stack));
        for (k, &v) in p.order.iter().enumerate() {
            x[v] = y[(k, 0)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path graph's tridiagonal SPD matrix against a dense solve.
    #[test]
    fn factor_and_solve_match_a_dense_solve() {
        for n in [3usize, 40, 700] {
            let edges: Vec<[u32; 2]> = (0..n as u32 - 1)
                .map(|i| [i, i + 1])
                .chain([[0, n as u32 - 1]])
                .collect();
            let pattern = CholeskyPattern::new(n, &edges, usize::MAX).unwrap();
            let mut f = pattern.new_factor().unwrap();
            let mut dense = vec![0.0; n * n];
            for v in 0..n {
                let d = 3.0 + (v % 5) as f64;
                f.values_mut()[pattern.diagonal_slot(v)] = d;
                dense[v * n + v] = d;
            }
            for (e, &[a, b]) in edges.iter().enumerate() {
                let w = -1.0 - 0.1 * (e % 3) as f64;
                f.values_mut()[pattern.edge_slot(e)] = w;
                dense[a as usize * n + b as usize] = w;
                dense[b as usize * n + a as usize] = w;
            }
            f.factorize().unwrap();
            let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let mut x = b.clone();
            f.solve_in_place(&mut x, &mut pattern.new_workspace().unwrap());
            for i in 0..n {
                let ax: f64 = (0..n).map(|j| dense[i * n + j] * x[j]).sum();
                assert!((ax - b[i]).abs() < 1e-10, "n={n} row {i}: {ax} vs {}", b[i]);
            }
        }
    }
}
