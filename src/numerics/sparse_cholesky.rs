//! Sparse Cholesky factorisation of SPD matrices whose pattern is a mesh graph (diagonal plus
//! one entry per edge): faer's supernodal symbolic analysis done once, numeric factorisations
//! and single-vector triangular solves as often as the values change. The eigen solver factors
//! one grounded Laplacian; the GCF flow (eq. 3.9) factors a new matrix on the same pattern at
//! every time step of every source, so the pattern, its ordering and the symbolic analysis are
//! built once and shared (read-only) by the worker threads.
//!
//! Why one long file: the pattern, its ordering, the symbolic analysis, the numeric factors, the
//! single-vector solve and the 8-wide f32 block solve (AVX2 and portable code, bit-identical)
//! all read one private supernode layout; split, that layout would have to be public. About a
//! sixth is tests.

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
    /// (A factor rounded to f32 for this single-vector solve was no faster: its sweeps are
    /// bound by their short loops, not by memory traffic. The block solve is in f32.)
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

impl Supernodes {
    /// The factor rounded to f32 for `solve_block8`, in units of a power of two u near its
    /// largest diagonal entry (dividing by u is exact), with 1 / L_jj in the same units:
    /// L / u and u / L_jj, so that neither overflows nor flushes to zero on a mesh of any
    /// scale. Returns u.
    fn round_to_f32(&self, values: &[f64], factor: &mut [f32], inverse: &mut [f32]) -> f64 {
        let diagonal = |s: usize| {
            let nc = self.ncols[s];
            let nr = nc + self.pattern_offset[s + 1] - self.pattern_offset[s];
            (0..nc).map(move |j| values[self.value_offset[s] + j * nr + j])
        };
        let largest = (0..self.start.len())
            .flat_map(diagonal)
            .fold(0.0f64, f64::max);
        let unit = power_of_two_at_most(largest);
        // The reciprocal of a power of two is exact, so this multiplication is the division.
        let per_unit = 1.0 / unit;
        for (r, &l) in factor.iter_mut().zip(values) {
            *r = (l * per_unit) as f32;
        }
        let diagonals = (0..self.start.len()).flat_map(diagonal);
        for (r, d) in inverse.iter_mut().zip(diagonals) {
            *r = (unit / d) as f32;
        }
        unit
    }

    /// `solve` for 8 right-hand sides interleaved (y[i * 8 + c]), in f32 on the factor rounded
    /// by `round_to_f32` (its units: y ← u² (L Lᵀ)⁻¹ y): each entry of the factor is read once
    /// for all 8, and a row of 8 is one vector. It is only the group flow's preconditioner,
    /// whose PCG keeps its residuals in f64, so it need not be exact: it differs from `solve`
    /// by ~1e-6 relative. Measured at 11k vertices (camelhead, same process,
    /// `bench/block_solve_timing.rs`): in f64, 8 right-hand sides took 1.36 ms against
    /// 0.63 ms for one, then 0.92 ms once written for the latency of their vector operations
    /// (`solve_block8_lanes`); on an AVX2-only machine, where a row of 8 f64 takes two
    /// vectors, f64 took 0.92–1.52 ms and f32 0.66–0.92 ms (three runs; 1.4–1.65×). On
    /// AVX-512 machines an f32 copy of the factor alone (y in f64) not
    /// worth keeping (at most ~5 % of a step: the solve was bound by its row updates, not by
    /// bytes); with y in f32 too, a row is one 256-bit vector on either machine.
    pub(crate) fn solve_block8(&self, values: &[f32], inverse_diagonal: &[f32], y: &mut [f32]) {
        assert_eq!(y.len(), self.perm_fwd.len() * 8);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above); y holds 8 per row.
                unsafe { self.solve_block8_avx2(values, inverse_diagonal, y) };
                return;
            }
        }
        // SAFETY: y holds 8 per row.
        unsafe { self.solve_block8_lanes::<lanes::Portable>(values, inverse_diagonal, y) };
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_block8_avx2(&self, values: &[f32], inverse_diagonal: &[f32], y: &mut [f32]) {
        unsafe { self.solve_block8_lanes::<lanes::Avx2>(values, inverse_diagonal, y) };
    }

    /// The sweeps of `solve` on rows of 8 (one `Lanes` value each); rows are addressed by
    /// the factor's own indices, which are < n, and y has 8 n entries (checked by the caller).
    /// A row is one vector, so the sweeps are bound by the latency of dependent vector
    /// operations. Against `solve`'s order, measured on camelhead in f64 on AVX-512 (one
    /// block solve 1.21 → 0.92 ms, the group flow 2.55 → 2.25 ms per source and step, one
    /// thread):
    /// - forward, a wide supernode's below-diagonal rows are summed over its columns in
    ///   registers, four rows at a time, instead of in a buffer stored and reloaded per column
    ///   (15 %);
    /// - backward, each column's dot product runs in four partial sums, not one chain (5 %);
    /// - the diagonal is applied as a reciprocal computed at the factorisation: a division's
    ///   latency sits on the path from one column to the next (2 %);
    /// - no software prefetch of the next block in the backward sweep (it cost 8 % here).
    #[inline(always)]
    unsafe fn solve_block8_lanes<L: lanes::Lanes>(
        &self,
        values: &[f32],
        inverse_diagonal: &[f32],
        y: &mut [f32],
    ) {
        let yp = y.as_mut_ptr();
        let ns = self.start.len();
        // SAFETY (all row accesses below): every row index is a factor row < n, so the 8
        // entries at 8 × row lie inside y, or inside tmp for its own rows.
        unsafe {
            // Forward: L Z = Y.
            for s in 0..ns {
                let (start, nc) = (self.start[s], self.ncols[s]);
                let pat = &self.pattern[self.pattern_offset[s]..self.pattern_offset[s + 1]];
                let nr = nc + pat.len();
                let block = &values[self.value_offset[s]..self.value_offset[s] + nr * nc];
                if nc == 1 {
                    let xj = L::load(yp.add(start * 8)).mul(L::splat(inverse_diagonal[start]));
                    xj.store(yp.add(start * 8));
                    for (&r, &l) in pat.iter().zip(&block[1..]) {
                        let t = yp.add(r as usize * 8);
                        L::load(t).sub(L::splat(l).mul(xj)).store(t);
                    }
                    continue;
                }
                for j in 0..nc {
                    let col = &block[j * nr..(j + 1) * nr];
                    let xj =
                        L::load(yp.add((start + j) * 8)).mul(L::splat(inverse_diagonal[start + j]));
                    xj.store(yp.add((start + j) * 8));
                    for (i, &l) in col.iter().enumerate().take(nc).skip(j + 1) {
                        let t = yp.add((start + i) * 8);
                        L::load(t).sub(L::splat(l).mul(xj)).store(t);
                    }
                }
                let bp = block.as_ptr().add(nc);
                let xs = yp.add(start * 8) as *const f32;
                let quads = pat.len() / 4;
                for q in 0..quads {
                    let k = 4 * q;
                    let zero = L::zero();
                    let (mut a0, mut a1, mut a2, mut a3) = (zero, zero, zero, zero);
                    for j in 0..nc {
                        let xj = L::load(xs.add(j * 8));
                        let l = bp.add(j * nr + k);
                        a0 = a0.add(L::splat(*l).mul(xj));
                        a1 = a1.add(L::splat(*l.add(1)).mul(xj));
                        a2 = a2.add(L::splat(*l.add(2)).mul(xj));
                        a3 = a3.add(L::splat(*l.add(3)).mul(xj));
                    }
                    for (a, r) in [a0, a1, a2, a3].into_iter().zip(&pat[k..k + 4]) {
                        let t = yp.add(*r as usize * 8);
                        L::load(t).sub(a).store(t);
                    }
                }
                for k in 4 * quads..pat.len() {
                    let mut a = L::zero();
                    for j in 0..nc {
                        a = a.add(L::splat(*bp.add(j * nr + k)).mul(L::load(xs.add(j * 8))));
                    }
                    let t = yp.add(pat[k] as usize * 8);
                    L::load(t).sub(a).store(t);
                }
            }
            // Backward: Lᵀ Y = Z.
            for s in (0..ns).rev() {
                let (start, nc) = (self.start[s], self.ncols[s]);
                let pat = &self.pattern[self.pattern_offset[s]..self.pattern_offset[s + 1]];
                let nr = nc + pat.len();
                let block = &values[self.value_offset[s]..self.value_offset[s] + nr * nc];
                for j in (0..nc).rev() {
                    let col = &block[j * nr..(j + 1) * nr];
                    let below = &col[nc..];
                    let (mut a0, mut a1, mut a2, mut a3) =
                        (L::zero(), L::zero(), L::zero(), L::zero());
                    let quads = pat.len() / 4;
                    for q in 0..quads {
                        let k = 4 * q;
                        let term = |k: usize| {
                            L::splat(*below.get_unchecked(k))
                                .mul(L::load(yp.add(*pat.get_unchecked(k) as usize * 8)))
                        };
                        a0 = a0.add(term(k));
                        a1 = a1.add(term(k + 1));
                        a2 = a2.add(term(k + 2));
                        a3 = a3.add(term(k + 3));
                    }
                    for k in 4 * quads..pat.len() {
                        a0 = a0.add(L::splat(below[k]).mul(L::load(yp.add(pat[k] as usize * 8))));
                    }
                    let mut sum = L::load(yp.add((start + j) * 8)).sub(a0.add(a1).add(a2.add(a3)));
                    for (i, &l) in col.iter().enumerate().take(nc).skip(j + 1) {
                        sum = sum.sub(L::splat(l).mul(L::load(yp.add((start + i) * 8))));
                    }
                    sum.mul(L::splat(inverse_diagonal[start + j]))
                        .store(yp.add((start + j) * 8));
                }
            }
        }
    }
}

/// Eight f32 lanes as one AVX2 register or a plain array: the same IEEE operations (no fused
/// multiply-add), so both paths give the same bits.
mod lanes {
    pub trait Lanes: Copy {
        unsafe fn load(p: *const f32) -> Self;
        unsafe fn store(self, p: *mut f32);
        unsafe fn splat(x: f32) -> Self;
        unsafe fn zero() -> Self;
        unsafe fn add(self, o: Self) -> Self;
        unsafe fn sub(self, o: Self) -> Self;
        unsafe fn mul(self, o: Self) -> Self;
    }

    #[derive(Clone, Copy)]
    pub struct Portable([f32; 8]);
    impl Lanes for Portable {
        #[inline(always)]
        unsafe fn load(p: *const f32) -> Self {
            Portable(unsafe { *(p as *const [f32; 8]) })
        }
        #[inline(always)]
        unsafe fn store(self, p: *mut f32) {
            unsafe { *(p as *mut [f32; 8]) = self.0 };
        }
        #[inline(always)]
        unsafe fn splat(x: f32) -> Self {
            Portable([x; 8])
        }
        #[inline(always)]
        unsafe fn zero() -> Self {
            Portable([0.0; 8])
        }
        #[inline(always)]
        unsafe fn add(self, o: Self) -> Self {
            Portable(std::array::from_fn(|c| self.0[c] + o.0[c]))
        }
        #[inline(always)]
        unsafe fn sub(self, o: Self) -> Self {
            Portable(std::array::from_fn(|c| self.0[c] - o.0[c]))
        }
        #[inline(always)]
        unsafe fn mul(self, o: Self) -> Self {
            Portable(std::array::from_fn(|c| self.0[c] * o.0[c]))
        }
    }

    #[cfg(target_arch = "x86_64")]
    pub use x86::Avx2;

    #[cfg(target_arch = "x86_64")]
    mod x86 {
        use super::Lanes;
        use std::arch::x86_64::*;

        #[derive(Clone, Copy)]
        pub struct Avx2(__m256);
        impl Lanes for Avx2 {
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn load(p: *const f32) -> Self {
                Avx2(unsafe { _mm256_loadu_ps(p) })
            }
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn store(self, p: *mut f32) {
                unsafe { _mm256_storeu_ps(p, self.0) }
            }
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn splat(x: f32) -> Self {
                Avx2(_mm256_set1_ps(x))
            }
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn zero() -> Self {
                Avx2(_mm256_setzero_ps())
            }
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn add(self, o: Self) -> Self {
                Avx2(_mm256_add_ps(self.0, o.0))
            }
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn sub(self, o: Self) -> Self {
                Avx2(_mm256_sub_ps(self.0, o.0))
            }
            #[inline]
            #[target_feature(enable = "avx2")]
            unsafe fn mul(self, o: Self) -> Self {
                Avx2(_mm256_mul_ps(self.0, o.0))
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

/// A graph in compressed form: the neighbours of v are `adjncy[xadj[v]..xadj[v + 1]]`, joined
/// to v by the edges `adj_edge[..]` (indices into the edge list).
pub(crate) struct GraphAdjacency {
    pub(crate) xadj: Vec<usize>,
    pub(crate) adjncy: Vec<u32>,
    pub(crate) adj_edge: Vec<u32>,
}

impl GraphAdjacency {
    /// `edges` are (a, b) with a != b, each pair once, vertices < n.
    pub(crate) fn new(n: usize, edges: &[[u32; 2]]) -> Result<GraphAdjacency> {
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
        Ok(GraphAdjacency {
            xadj,
            adjncy,
            adj_edge,
        })
    }

    pub(crate) fn neighbours(&self, v: usize) -> &[u32] {
        &self.adjncy[self.xadj[v]..self.xadj[v + 1]]
    }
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
    /// The vertex of each slot's row (`order[row_idx[s]]`): the products read it instead of
    /// two dependent lookups; a column's first slot is its diagonal.
    slot_vertex: Vec<u32>,
    /// `block_order[k]` is the vertex of row k in the numbering the block solve works in
    /// (the factor's rows; the vertices' own where there are no supernodes), and
    /// `slot_block_row` each slot's row in it: the group flow keeps its PCG vectors in this
    /// numbering, so that a block solve permutes nothing.
    block_order: Vec<u32>,
    slot_block_row: Vec<u32>,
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
        let GraphAdjacency {
            xadj,
            adjncy,
            adj_edge,
        } = GraphAdjacency::new(n, edges)?;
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
        let slot_vertex: Vec<u32> = row_idx.iter().map(|&r| order[r] as u32).collect();
        let block_order: Vec<u32> = match &supernodes {
            Some(sn) => sn.perm_fwd.iter().map(|&v| v as u32).collect(),
            None => (0..n as u32).collect(),
        };
        let mut block_row_of = vec![0u32; n];
        for (k, &v) in block_order.iter().enumerate() {
            block_row_of[v as usize] = k as u32;
        }
        let slot_block_row = slot_vertex
            .iter()
            .map(|&v| block_row_of[v as usize])
            .collect();
        Ok(CholeskyPattern {
            n,
            slot_vertex,
            block_order,
            slot_block_row,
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

    /// Length of the matrix value array (`diagonal_slot` and `edge_slot` index it).
    pub fn value_len(&self) -> usize {
        self.row_idx.len()
    }

    /// Y = A_c X_c for B matrices on this pattern at once, values interleaved
    /// (values[slot * B + c]) and so are x and y (x[k * B + c]), rows numbered in
    /// `block_order` (the group flow's PCG numbering).
    pub fn apply_block_in_block_order<const B: usize>(
        &self,
        values: &[f64],
        x: &[f64],
        y: &mut [f64],
    ) {
        self.apply_block_rows::<B>(&self.slot_block_row, values, x, y);
    }

    /// The numbering `solve_block8_rounded_in_block_order` and `apply_block_in_block_order`
    /// work in: `block_order()[k]` is the vertex of row k.
    pub fn block_order(&self) -> &[u32] {
        &self.block_order
    }

    fn apply_block_rows<const B: usize>(
        &self,
        rows: &[u32],
        values: &[f64],
        x: &[f64],
        y: &mut [f64],
    ) {
        #[cfg(target_arch = "x86_64")]
        {
            if B.is_multiple_of(8) && std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU has AVX-512F (checked just above).
                unsafe { self.apply_block_avx512::<B>(rows, values, x, y) };
                return;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                unsafe { self.apply_block_avx2::<B>(rows, values, x, y) };
                return;
            }
        }
        self.apply_block_portable::<B>(rows, values, x, y);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn apply_block_avx512<const B: usize>(
        &self,
        rows: &[u32],
        values: &[f64],
        x: &[f64],
        y: &mut [f64],
    ) {
        self.apply_block_portable::<B>(rows, values, x, y);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn apply_block_avx2<const B: usize>(
        &self,
        rows: &[u32],
        values: &[f64],
        x: &[f64],
        y: &mut [f64],
    ) {
        self.apply_block_portable::<B>(rows, values, x, y);
    }

    /// y = A x for B matrices on the pattern (values[slot · B + c]) and B vectors, rows
    /// numbered by `rows` (each slot's row).
    #[inline(always)]
    fn apply_block_portable<const B: usize>(
        &self,
        rows: &[u32],
        values: &[f64],
        x: &[f64],
        y: &mut [f64],
    ) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            let (first, end) = (self.col_ptr[j], self.col_ptr[j + 1]);
            let vj = rows[first] as usize;
            let xj: [f64; B] = x[vj * B..vj * B + B].try_into().unwrap();
            let mut acc = [0.0; B];
            let a = &values[first * B..first * B + B];
            for c in 0..B {
                acc[c] += a[c] * xj[c];
            }
            for (s, &vi) in rows[first + 1..end].iter().enumerate() {
                let (s, vi) = (first + 1 + s, vi as usize);
                let a = &values[s * B..s * B + B];
                let xi = &x[vi * B..vi * B + B];
                for c in 0..B {
                    acc[c] += a[c] * xi[c];
                }
                let yi = &mut y[vi * B..vi * B + B];
                for c in 0..B {
                    yi[c] += a[c] * xj[c];
                }
            }
            let yj = &mut y[vj * B..vj * B + B];
            for c in 0..B {
                yj[c] += acc[c];
            }
        }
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
            rounded: None,
            stack: MemBuffer::try_new(req)
                .map_err(|_| Error::too_large("cannot allocate the Cholesky workspace"))?,
        })
    }

    /// `new_factor` that also keeps its factor rounded to f32 for
    /// `solve_block8_rounded_in_block_order` (half the factor's bytes more).
    pub fn new_block_factor(&self) -> Result<CholeskyFactor<'_>> {
        let mut factor = self.new_factor()?;
        if self.supernodes.is_some() {
            factor.rounded = Some(RoundedFactor {
                factor: zeroed_large(self.symbolic.len_val(), 0.0, "rounded Cholesky factor")?,
                inverse_diagonal: zeroed_large(self.n, 0.0, "rounded Cholesky factor")?,
                unit: 1.0,
            });
        }
        Ok(factor)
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
    /// Kept by a `new_block_factor` with supernodes.
    rounded: Option<RoundedFactor>,
    stack: MemBuffer,
}

/// The factor in f32 for the block solve (`Supernodes::round_to_f32`), with 1 / L_jj, in
/// units of `unit`. Rounded at every factorisation (a pass over the factor, a fraction of the
/// factorisation's time) rather than on the first block solve, so that it is never stale.
struct RoundedFactor {
    factor: Vec<f32>,
    inverse_diagonal: Vec<f32>,
    unit: f64,
}

/// The largest power of two ≤ x for a normal positive x, else 1.
pub(crate) fn power_of_two_at_most(x: f64) -> f64 {
    if x.is_normal() && x > 0.0 {
        f64::from_bits(x.to_bits() & 0x7ff0_0000_0000_0000)
    } else {
        1.0
    }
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
            .map_err(|e| {
                Error::numerical(format!("the matrix is not positive definite ({e:?})"))
            })?;
        if let (Some(sn), Some(r)) = (&p.supernodes, &mut self.rounded) {
            r.unit = sn.round_to_f32(&self.factor, &mut r.factor, &mut r.inverse_diagonal);
        }
        Ok(())
    }

    /// y = A x with the current `values` (not the factor), x and y in vertex numbering.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let p = self.pattern;
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..p.n {
            let (first, end) = (p.col_ptr[j], p.col_ptr[j + 1]);
            let vj = p.slot_vertex[first] as usize;
            let xj = x[vj];
            let mut acc = 0.0;
            acc += self.values[first] * xj;
            for (a, &vi) in self.values[first + 1..end]
                .iter()
                .zip(&p.slot_vertex[first + 1..end])
            {
                acc += a * x[vi as usize];
                y[vi as usize] += a * xj;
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

    /// Y ← u² A⁻¹ Y in f32 for 8 right-hand sides interleaved in the pattern's
    /// `block_order` (y[k * 8 + c]), with the last factorisation rounded to f32
    /// (`Supernodes::solve_block8`); returns 1 / u², the power of two that turns Y into A⁻¹
    /// of the input (exactly: it only undoes the rounded factor's units). Scale each column
    /// to about unit size before (a power of two keeps that exact too), so that neither the
    /// right-hand side nor the solution leaves f32's range. A factor from `new_factor` (not
    /// `new_block_factor`) is a caller's mistake and panics.
    pub fn solve_block8_rounded_in_block_order(
        &self,
        y: &mut [f32],
        ws: &mut SolveWorkspace,
    ) -> f64 {
        const B: usize = 8;
        let p = self.pattern;
        assert_eq!(y.len(), p.n * B);
        let Some(sn) = &p.supernodes else {
            // Without supernodes (not built by `CholeskyPattern::new`, which always asks
            // faer for them) the block order is the vertices' own: column by column in f64.
            let mut column = vec![0.0; p.n];
            for c in 0..B {
                for (v, x) in column.iter_mut().enumerate() {
                    *x = y[v * B + c] as f64;
                }
                self.solve_in_place(&mut column, ws);
                for (v, &x) in column.iter().enumerate() {
                    y[v * B + c] = x as f32;
                }
            }
            return 1.0;
        };
        let r = self
            .rounded
            .as_ref()
            .expect("a block factor (`new_block_factor`)");
        sn.solve_block8(&r.factor, &r.inverse_diagonal, y);
        1.0 / (r.unit * r.unit)
    }

    /// y ← A⁻¹ y for one vector in the pattern's `block_order` (nothing is permuted).
    pub fn solve_in_block_order(&self, y: &mut [f64], ws: &mut SolveWorkspace) {
        match &self.pattern.supernodes {
            Some(sn) => sn.solve(&self.factor, y, &mut ws.tmp),
            // Without supernodes the block order is the vertices' own.
            None => self.solve_in_place(y, ws),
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

    /// A grid with diagonals (its factor has multi-column supernodes), weights varying.
    fn grid_factor(side: usize) -> (CholeskyPattern, Vec<[u32; 2]>) {
        let id = |i: usize, j: usize| (i * side + j) as u32;
        let mut edges = Vec::new();
        for i in 0..side {
            for j in 0..side {
                if j + 1 < side {
                    edges.push([id(i, j), id(i, j + 1)]);
                }
                if i + 1 < side {
                    edges.push([id(i, j), id(i + 1, j)]);
                }
                if i + 1 < side && j + 1 < side {
                    edges.push([id(i, j), id(i + 1, j + 1)]);
                }
            }
        }
        let pattern = CholeskyPattern::new(side * side, &edges, usize::MAX).unwrap();
        (pattern, edges)
    }

    fn fill_values(pattern: &CholeskyPattern, edges: &[[u32; 2]], seed: usize, values: &mut [f64]) {
        values.iter_mut().for_each(|x| *x = 0.0);
        for (e, &[a, b]) in edges.iter().enumerate() {
            let w = 0.5 + ((e * 7 + seed * 13) % 11) as f64 * 0.3;
            values[pattern.edge_slot(e)] = -w;
            values[pattern.diagonal_slot(a as usize)] += w;
            values[pattern.diagonal_slot(b as usize)] += w;
        }
        for v in 0..pattern.n() {
            values[pattern.diagonal_slot(v)] += 0.01 + (v % 3) as f64 * 0.01;
        }
    }

    /// The 8-wide f32 block solve against 8 single f64 solves, on matrices scaled by 1, 1e-60
    /// and 1e60, and the path the CPU takes (AVX2 where it has it) against the portable one
    /// bit for bit.
    #[test]
    fn block_solve_matches_single_solves_on_every_path() {
        let (pattern, edges) = grid_factor(30);
        let n = pattern.n();
        // Any scale: the rounded factor's units keep f32 in range (1e30² overflows f32).
        for scale in [1.0, 1e-30, 1e30] {
            let mut f = pattern.new_block_factor().unwrap();
            fill_values(&pattern, &edges, 0, f.values_mut());
            f.values_mut().iter_mut().for_each(|a| *a *= scale * scale);
            f.factorize().unwrap();
            let sn = pattern.supernodes.as_ref().unwrap();
            assert!(sn.ncols.iter().any(|&c| c > 1), "no wide supernode to test");
            let mut ws = pattern.new_workspace().unwrap();
            let order = pattern.block_order();
            assert!(
                order
                    .iter()
                    .zip(&sn.perm_fwd)
                    .all(|(&a, &b)| a as usize == b)
            );
            let rhs: Vec<f64> = (0..n * 8).map(|i| ((i * 37) % 101) as f64 - 50.0).collect();
            let mut block: Vec<f32> = (0..n * 8)
                .map(|i| rhs[order[i / 8] as usize * 8 + i % 8] as f32)
                .collect();
            let input = block.clone();
            let units = f.solve_block8_rounded_in_block_order(&mut block, &mut ws);
            for c in 0..8 {
                let mut x: Vec<f64> = (0..n).map(|v| rhs[v * 8 + c]).collect();
                f.solve_in_place(&mut x, &mut ws);
                let largest = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (k, &v) in order.iter().enumerate() {
                    let y = block[k * 8 + c] as f64 * units;
                    // f32's rounding, through the factor's condition (about 1e3 here).
                    assert!(
                        (y - x[v as usize]).abs() <= 1e-4 * largest,
                        "scale {scale}, column {c} row {v}: {y} against {}",
                        x[v as usize]
                    );
                }
            }
            let r = f.rounded.as_ref().unwrap();
            let mut portable = input.clone();
            // SAFETY: 8 entries per row.
            unsafe {
                sn.solve_block8_lanes::<lanes::Portable>(
                    &r.factor,
                    &r.inverse_diagonal,
                    &mut portable,
                )
            };
            assert!(
                block
                    .iter()
                    .zip(&portable)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
    }

    /// The interleaved product of 8 matrices against each matrix's own product, on every path,
    /// in vertex and in block order.
    #[test]
    fn block_product_matches_single_products() {
        let (pattern, edges) = grid_factor(12);
        let n = pattern.n();
        let slots = pattern.value_len();
        let mut f = pattern.new_factor().unwrap();
        let mut values = vec![0.0; slots * 8];
        let x: Vec<f64> = (0..n * 8)
            .map(|i| ((i * 29) % 53) as f64 * 0.1 - 2.0)
            .collect();
        let mut expected = vec![0.0; n * 8];
        for c in 0..8 {
            fill_values(&pattern, &edges, c, f.values_mut());
            for s in 0..slots {
                values[s * 8 + c] = f.values_mut()[s];
            }
            let xc: Vec<f64> = (0..n).map(|v| x[v * 8 + c]).collect();
            let mut yc = vec![0.0; n];
            f.apply(&xc, &mut yc);
            for v in 0..n {
                expected[v * 8 + c] = yc[v];
            }
        }
        let mut y = vec![0.0; n * 8];
        pattern.apply_block_rows::<8>(&pattern.slot_vertex, &values, &x, &mut y);
        let mut portable = vec![0.0; n * 8];
        pattern.apply_block_portable::<8>(&pattern.slot_vertex, &values, &x, &mut portable);
        // In block order: the same products, rows permuted.
        let order = pattern.block_order();
        let x_block: Vec<f64> = (0..n * 8)
            .map(|i| x[order[i / 8] as usize * 8 + i % 8])
            .collect();
        let mut y_block = vec![0.0; n * 8];
        pattern.apply_block_in_block_order::<8>(&values, &x_block, &mut y_block);
        for i in 0..n * 8 {
            let j = order[i / 8] as usize * 8 + i % 8;
            assert_eq!(
                y_block[i].to_bits(),
                y[j].to_bits(),
                "block order, entry {i}"
            );
        }
        for i in 0..n * 8 {
            assert!(
                (y[i] - expected[i]).abs() <= 1e-12 * (1.0 + expected[i].abs()),
                "entry {i}"
            );
            assert_eq!(
                y[i].to_bits(),
                portable[i].to_bits(),
                "entry {i}: paths differ"
            );
        }
    }
}
