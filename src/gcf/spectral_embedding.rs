//! The spectral embedding of one component from its GCF metric R (the GCF paper's Sect. 3.3.3):
//! the Gaussian affinity W = exp(−R²/2σ²) (eq. 3.12), N = Σ^−½ W Σ^−½ with Σ the row sums, and
//! Y = Λ^½ E from the K largest eigenpairs of N.
//!
//! Exact mode (R is n × n): W is cut to zero where R > 2σ, as the paper does, which makes it
//! sparse; its top eigenpairs come from a dense solver on small components and from Lanczos
//! with full reorthogonalisation otherwise.
//!
//! Landmark mode (R is m × n, m landmarks): the one-shot Nyström extension of Fowlkes, Belongie,
//! Chung and Malik (PAMI 2004). W ≈ Cᵀ A⁺ C with C = W(landmarks, ·) and A its landmark block;
//! degrees and N follow from that low-rank form, and its eigenvectors from an m × m problem.
//! No 2σ cutoff here: a cut kernel is not positive semi-definite, and A⁺ of an indefinite A
//! amplifies it. The uncut Gaussian leaks more affinity between parts than exact mode's cut
//! one at the same σ, so its width is not σ but `landmark_kernel_width`: the width at which it
//! gives the landmark block exact mode's leading spectrum. A itself is nearly singular on a
//! GCF metric (each part flattens into a plateau, so landmarks on one part have nearly equal
//! rows): its eigenvalues below `NYSTROM_RCOND` × the largest are dropped from the
//! pseudo-inverse.
//!
//! Why one long file: the exact and the Nyström embeddings share the kernel, the degrees, the
//! σ defaults and the eigen solve of N; about a fifth is tests.

use crate::error::{Error, Result, try_vec};
use crate::numerics::eigen::{pseudo_random_vector, symmetric_eigen};
use crate::progress::Progress;
use faer::Mat;

/// σ = this × the median of the off-diagonal entries of R (scale-free). On a GCF metric about
/// half the entries of a row are the far side of some neck, so the median is of the order of
/// the distance between parts; half of it puts the affinity at e^−2 at the median (where exact
/// mode's 2σ cutoff lies), below e^−8 at twice the median, and near 1 inside a flattened part.
pub const DEFAULT_SIGMA_FRACTION: f64 = 0.5;

/// Relative eigenvalue cutoff of the landmark block's pseudo-inverse. Measured on the
/// decimated knight (502 vertices, k = 6, Nyström rows taken from the exact metric): with 32
/// landmarks, labels agree with the exact embedding's on 70 % of the vertices at 1e-6, 77 % at
/// 1e-4 and 100 % at 1e-2; with 64 and 128 landmarks on ≥ 99.8 % at every cutoff.
pub const NYSTROM_RCOND: f64 = 1e-2;

/// Least degree of a vertex in the Nyström extension: its affinity to itself, W(x, x) = 1,
/// a lower bound of every true degree (see `embed_landmarks`).
const DEGREE_FLOOR: f64 = 1.0;

/// Components up to this size use the dense eigensolver in exact mode.
pub const DENSE_MAX: usize = 400;

/// Entries of R sampled for the median.
const SIGMA_SAMPLES: usize = 1 << 20;

/// n points in `dims` dimensions, row-major, and the eigenvalues of N they come from.
#[derive(Clone, Debug)]
pub struct Embedding {
    pub n: usize,
    pub dims: usize,
    pub coords: Vec<f64>,
    pub eigenvalues: Vec<f64>,
}

impl Embedding {
    pub fn row(&self, i: usize) -> &[f64] {
        &self.coords[i * self.dims..(i + 1) * self.dims]
    }

    /// The embedding by the `dims` largest eigenpairs alone (all of them when there are
    /// fewer): Y's first columns, as if only those had been computed.
    pub fn leading(&self, dims: usize) -> Embedding {
        let dims = dims.min(self.dims);
        let mut coords = Vec::with_capacity(self.n * dims);
        for i in 0..self.n {
            coords.extend_from_slice(&self.row(i)[..dims]);
        }
        Embedding {
            n: self.n,
            dims,
            coords,
            eigenvalues: self.eigenvalues[..dims].to_vec(),
        }
    }
}

/// The default σ: `DEFAULT_SIGMA_FRACTION` × the median of R's entries off the diagonal over
/// all pairs of the component's vertices (sampled with a fixed stride on large metrics, so
/// deterministic). Rows are R(source, ·); `weights[a]` is how many vertices source a stands for
/// (all 1 in exact mode; a landmark's Voronoi cell in landmark mode), so the median is taken
/// as if every vertex had its row. Returns 0 when every entry is 0 (a metric without
/// distances).
///
/// Why weighted: farthest-point landmarks are spread evenly over the *surface*, while exact
/// mode's median is over vertex pairs, so a mesh with uneven vertex density gives the two
/// modes different medians. Measured on camelhead (11k vertices, k = 6): exact σ 0.03375; the
/// plain median of the rows of 64 / 128 / 256 landmarks 0.02868 / 0.02942 / 0.03009, the
/// weighted one 0.03277 / 0.03325 / 0.03354. Nyström fed the exact rows at 64 landmarks gave
/// labels agreeing with exact mode's on 82.9 % of the vertices at the plain median and on
/// 99.1 % at the weighted one (`bench/exact_compare.rs`).
pub fn default_sigma(rows: &[f64], sources: &[u32], weights: &[f64], n: usize) -> f64 {
    debug_assert_eq!(sources.len(), weights.len());
    let total = rows.len();
    let stride = total.div_ceil(SIGMA_SAMPLES).max(1);
    let mut sample: Vec<(f64, f64)> = (0..total)
        .step_by(stride)
        .filter(|&i| sources[i / n] as usize != i % n)
        .map(|i| (rows[i], weights[i / n]))
        .collect();
    weighted_median(&mut sample).map_or(0.0, |median| DEFAULT_SIGMA_FRACTION * median)
}

/// Landmarks the kernel-width calibration looks at, at most: the first ones of the
/// farthest-point order (already spread over the whole component); a 256 × 256 eigenproblem
/// takes milliseconds, a few thousand would take seconds.
const CALIBRATION_LANDMARKS: usize = 256;
/// Leading eigenvalues whose match the calibration measures (those the automatic k reads).
const CALIBRATION_EIGENVALUES: usize = 11;
/// Widths tried, as fractions of σ: a coarse grid over this range, then a fine one around the
/// best (`CALIBRATION_COARSE`, `CALIBRATION_FINE` apart).
const CALIBRATION_RANGE: (f64, f64) = (0.5, 1.0);
const CALIBRATION_COARSE: f64 = 0.05;
const CALIBRATION_FINE: f64 = 0.01;

/// The width of landmark mode's Gaussian for exact mode's σ: the width at which the uncut
/// Gaussian exp(−R²/2w²) gives the landmark block the same leading spectrum of N as exact
/// mode's kernel, the Gaussian cut at 2σ, gives it (least squares over the leading
/// `CALIBRATION_EIGENVALUES` eigenvalues; w in `CALIBRATION_RANGE` × σ). The block is a
/// quadrature of the whole component: landmark a stands for `weights[a]` vertices, so its
/// N_ab = √w_a W_ab √w_b / √(d_a d_b) with d_a = Σ_b W_ab w_b.
///
/// Why: Nyström needs the uncut kernel (see the module doc), and at the same σ it leaks more
/// affinity between parts than the cut one does — W is still e^−2 at 2σ, where exact mode's is
/// 0 — so its eigenvalues past the first are lower and its parts merge sooner. Measured on
/// horse10k (k = 6) with the flows on the mesh itself: exact mode's eigenvalues 1, 0.98, 0.96,
/// 0.95, 0.90, 0.87, 0.54; landmark mode's at σ 1, 0.86, 0.83, 0.70, 0.58, 0.56, 0.47 (its
/// labels merged two hooves: 64 % agreement), at 0.8 σ 1, 0.98, 0.97, 0.95, 0.87, 0.87, 0.60
/// (99.4 %); exact mode's own labels turn into that merge only at 1.5 σ. The calibration gives
/// about 0.82 × σ there, 0.92 on camelhead, 0.93 on the decimated knight and 0.94 on spot.
pub fn landmark_kernel_width(
    rows: &[f64],
    sources: &[u32],
    weights: &[f64],
    n: usize,
    sigma: f64,
) -> Result<f64> {
    if !(sigma > 0.0) || sources.len() < 2 {
        return Ok(sigma);
    }
    let (block, cell) = calibration_block(rows, sources, weights, n);
    let m = cell.len();
    let count = CALIBRATION_EIGENVALUES.min(m);
    let target = block_spectrum(&block, &cell, sigma, true, count)?;
    let mismatch = |f: f64| -> Result<f64> {
        let got = block_spectrum(&block, &cell, f * sigma, false, count)?;
        Ok(got.iter().zip(&target).map(|(a, b)| (a - b).powi(2)).sum())
    };
    // Coarse grid, then the fine one around its best; ties keep the wider (nearer σ) width.
    let best_of = |grid: Vec<f64>| -> Result<f64> {
        let mut best = (f64::INFINITY, CALIBRATION_RANGE.1);
        for f in grid.into_iter().rev() {
            let e = mismatch(f)?;
            if e < best.0 {
                best = (e, f);
            }
        }
        Ok(best.1)
    };
    let (lo, hi) = CALIBRATION_RANGE;
    let steps = ((hi - lo) / CALIBRATION_COARSE).round() as usize;
    let coarse = best_of(
        (0..=steps)
            .map(|i| lo + i as f64 * CALIBRATION_COARSE)
            .collect(),
    )?;
    let fine_steps = (CALIBRATION_COARSE / CALIBRATION_FINE).round() as i64;
    let fine = best_of(
        (-fine_steps..=fine_steps)
            .map(|i| coarse + i as f64 * CALIBRATION_FINE)
            .filter(|f| (lo - 1e-12..=hi + 1e-12).contains(f))
            .collect(),
    )?;
    Ok(fine * sigma)
}

/// The symmetrised R among the first `CALIBRATION_LANDMARKS` landmarks (m' × m', row-major)
/// and their weights, each landmark left out adding its weight to the kept one nearest to it
/// in R (the smallest index on ties).
fn calibration_block(
    rows: &[f64],
    sources: &[u32],
    weights: &[f64],
    n: usize,
) -> (Vec<f64>, Vec<f64>) {
    let m = sources.len().min(CALIBRATION_LANDMARKS);
    let at = |a: usize, b: usize| rows[a * n + sources[b] as usize];
    let block = (0..m * m)
        .map(|k| 0.5 * (at(k / m, k % m) + at(k % m, k / m)))
        .collect();
    let mut cell = weights[..m].to_vec();
    for b in m..sources.len() {
        let nearest = (0..m)
            .min_by(|&x, &y| at(b, x).total_cmp(&at(b, y)))
            .unwrap_or(0);
        cell[nearest] += weights[b];
    }
    (block, cell)
}

/// The `count` largest eigenvalues of the landmark block's N (see `landmark_kernel_width`) for
/// the Gaussian of width `width`, cut at 2 × width when `cut`; largest first.
fn block_spectrum(
    block: &[f64],
    cell: &[f64],
    width: f64,
    cut: bool,
    count: usize,
) -> Result<Vec<f64>> {
    let m = cell.len();
    let inv = 1.0 / (2.0 * width * width);
    let w = |a: usize, b: usize| {
        let r = block[a * m + b];
        if cut && r > 2.0 * width {
            0.0
        } else {
            (-r * r * inv).exp()
        }
    };
    let degree: Vec<f64> = (0..m)
        .map(|a| (0..m).map(|b| w(a, b) * cell[b]).sum::<f64>())
        .collect();
    let scale: Vec<f64> = (0..m)
        .map(|a| (cell[a] / degree[a].max(f64::MIN_POSITIVE)).sqrt())
        .collect();
    let matrix = Mat::<f64>::from_fn(m, m, |a, b| scale[a] * w(a, b) * scale[b]);
    let (values, _) = symmetric_eigen(&matrix)?;
    Ok(values.iter().rev().take(count).copied().collect())
}

/// The first value, in increasing order, past which the weights add up to more than half of
/// their total (with equal weights: the element at index len/2 of the sorted values, the plain
/// median's choice). None for an empty sample.
fn weighted_median(sample: &mut [(f64, f64)]) -> Option<f64> {
    let first = sample.first()?.1;
    if sample.iter().all(|&(_, w)| w == first) {
        let mid = sample.len() / 2;
        let (_, median, _) = sample.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0));
        return Some(median.0);
    }
    sample.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let half = 0.5 * sample.iter().map(|&(_, w)| w).sum::<f64>();
    let mut sum = 0.0;
    for &(value, w) in sample.iter() {
        sum += w;
        if sum > half {
            return Some(value);
        }
    }
    sample.last().map(|&(value, _)| value)
}

/// Exact mode: the K = `dims` largest eigenpairs of N built from the full n × n R.
pub fn embed_exact(
    rows: &[f64],
    n: usize,
    sigma: f64,
    dims: usize,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Embedding> {
    let dims = dims.min(n);
    progress.report(0.0, "affinity")?;
    let w = CutAffinity::new(rows, n, sigma, memory_limit)?;
    let (values, vectors) = if n <= DENSE_MAX {
        dense_top_eigenpairs(&w, dims)?
    } else {
        lanczos_top_eigenpairs(&w, dims, memory_limit, progress)?
    };
    progress.report(1.0, "embedding")?;
    let emb = scaled_embedding(n, &values, |i, j| vectors[j][i]);
    check_embedding(&emb)?;
    Ok(emb)
}

/// The embedding stage's check: every eigenvalue and coordinate finite, or a numerical
/// failure naming the first that is not (k-means would otherwise reject it as a bad input).
fn check_embedding(emb: &Embedding) -> Result<()> {
    if let Some(j) = emb.eigenvalues.iter().position(|l| !l.is_finite()) {
        return Err(Error::numerical(format!(
            "embedding: eigenvalue {j} of N is not finite ({})",
            emb.eigenvalues[j]
        )));
    }
    if let Some(k) = emb.coords.iter().position(|x| !x.is_finite()) {
        let dims = emb.dims.max(1);
        return Err(Error::numerical(format!(
            "embedding: coordinate {} of vertex {} is not finite ({})",
            k % dims,
            k / dims,
            emb.coords[k]
        )));
    }
    Ok(())
}

/// Y = Λ^½ E (eigenvalues clamped at 0: the top few of N are positive; rounding aside).
fn scaled_embedding(n: usize, values: &[f64], e: impl Fn(usize, usize) -> f64) -> Embedding {
    let dims = values.len();
    let scale: Vec<f64> = values.iter().map(|l| l.max(0.0).sqrt()).collect();
    let mut coords = vec![0.0; n * dims];
    for i in 0..n {
        for j in 0..dims {
            coords[i * dims + j] = scale[j] * e(i, j);
        }
    }
    Embedding {
        n,
        dims,
        coords,
        eigenvalues: values.to_vec(),
    }
}

/// N = Σ^−½ W Σ^−½ for the Gaussian affinity cut at 2σ, in compressed rows.
struct CutAffinity {
    n: usize,
    row_start: Vec<usize>,
    cols: Vec<u32>,
    values: Vec<f64>,
}

impl CutAffinity {
    fn new(rows: &[f64], n: usize, sigma: f64, memory_limit: usize) -> Result<Self> {
        let cutoff = 2.0 * sigma;
        let kept = |r: f64| r <= cutoff;
        let nnz: usize = rows.iter().filter(|&&r| kept(r)).count();
        let bytes = nnz.saturating_mul(12);
        if bytes > memory_limit {
            return Err(Error::too_large(format!(
                "the cut affinity of a {n}-vertex component has {nnz} entries ({bytes} bytes), over the memory limit of {memory_limit} bytes"
            )));
        }
        let mut row_start = try_vec(n + 1, 0usize, "affinity rows")?;
        let mut cols = Vec::new();
        cols.try_reserve_exact(nnz)
            .map_err(|_| Error::too_large("affinity: out of memory"))?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(nnz)
            .map_err(|_| Error::too_large("affinity: out of memory"))?;
        // sigma = 0 (all of R is 0): every kept entry has affinity 1.
        let inv = if sigma > 0.0 {
            1.0 / (2.0 * sigma * sigma)
        } else {
            0.0
        };
        let mut degree = vec![0.0; n];
        for i in 0..n {
            for (j, &r) in rows[i * n..(i + 1) * n].iter().enumerate() {
                if kept(r) {
                    let w = (-r * r * inv).exp();
                    cols.push(j as u32);
                    values.push(w);
                    degree[i] += w;
                }
            }
            row_start[i + 1] = cols.len();
        }
        // The diagonal (R = 0, W = 1) keeps every degree ≥ 1.
        let scale: Vec<f64> = degree.iter().map(|d| 1.0 / d.sqrt()).collect();
        for i in 0..n {
            for k in row_start[i]..row_start[i + 1] {
                values[k] *= scale[i] * scale[cols[k] as usize];
            }
        }
        Ok(CutAffinity {
            n,
            row_start,
            cols,
            values,
        })
    }

    fn apply(&self, x: &[f64], y: &mut [f64]) {
        for i in 0..self.n {
            let mut s = 0.0;
            for k in self.row_start[i]..self.row_start[i + 1] {
                s += self.values[k] * x[self.cols[k] as usize];
            }
            y[i] = s;
        }
    }
}

/// The `count` largest eigenpairs, largest first, from a dense decomposition.
fn dense_top_eigenpairs(w: &CutAffinity, count: usize) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let n = w.n;
    let mut a = Mat::<f64>::zeros(n, n);
    for i in 0..n {
        for k in w.row_start[i]..w.row_start[i + 1] {
            a[(i, w.cols[k] as usize)] = w.values[k];
        }
    }
    let (values, vectors) = symmetric_eigen(&a)?;
    let picked: Vec<usize> = (0..count).map(|j| n - 1 - j).collect();
    Ok((
        picked.iter().map(|&j| values[j]).collect(),
        picked
            .iter()
            .map(|&j| vectors.col_as_slice(j).to_vec())
            .collect(),
    ))
}

/// Ritz residual below which a pair counts as converged (N's spectrum lies in [−1, 1]).
const LANCZOS_TOLERANCE: f64 = 1e-9;

/// The `count` largest eigenpairs of N by Lanczos with full reorthogonalisation, the basis
/// grown until every wanted Ritz pair has converged. The start vector is fixed, so the result
/// is deterministic. An exhausted Krylov space (N with fewer distinct eigenvalues than the
/// basis) is continued with a fresh vector orthogonal to the basis.
fn lanczos_top_eigenpairs(
    w: &CutAffinity,
    count: usize,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let n = w.n;
    let max_basis = n.min((4 * count + 40).max(120)).min(n).max(count);
    let bytes = n.saturating_mul(max_basis + 1).saturating_mul(8);
    if bytes > memory_limit {
        return Err(Error::too_large(format!(
            "the Lanczos basis of a {n}-vertex component needs {bytes} bytes, over the memory limit of {memory_limit} bytes"
        )));
    }
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(max_basis);
    let mut alpha: Vec<f64> = vec![];
    let mut beta: Vec<f64> = vec![]; // beta[j] couples basis j and j + 1
    let mut v = pseudo_random_vector(n, 17);
    normalize(&mut v);
    let mut wv = vec![0.0; n];
    let mut fresh_seed = 18;
    loop {
        w.apply(&v, &mut wv);
        let a = dot(&v, &wv);
        basis.push(std::mem::take(&mut v));
        alpha.push(a);
        // Two passes of classical Gram–Schmidt against the whole basis.
        for _ in 0..2 {
            for b in &basis {
                let c = dot(b, &wv);
                axpy(-c, b, &mut wv);
            }
        }
        let m = basis.len();
        let mut b = dot(&wv, &wv).sqrt();
        progress.report(m as f32 / max_basis as f32, "embedding")?;
        let check = m >= count && (m.is_multiple_of(8) || m == max_basis || b < 1e-12);
        if check {
            let (values, s) = tridiagonal_eigen(&alpha, &beta)?;
            let converged = (0..count).all(|j| {
                let col = m - 1 - j;
                (b * s[(m - 1, col)]).abs() < LANCZOS_TOLERANCE
            });
            if converged || m == max_basis || m == n {
                if !converged && m < n {
                    return Err(Error::numerical(format!(
                        "Lanczos did not converge on the {count} largest eigenpairs of a {n}-vertex affinity within {m} vectors"
                    )));
                }
                return Ok(top_ritz_pairs(&basis, &values, &s, count));
            }
        }
        if b < 1e-12 {
            // Invariant subspace: continue from a fresh direction (beta = 0 decouples T).
            wv = pseudo_random_vector(n, fresh_seed);
            fresh_seed += 1;
            for _ in 0..2 {
                for q in &basis {
                    let c = dot(q, &wv);
                    axpy(-c, q, &mut wv);
                }
            }
            let norm = dot(&wv, &wv).sqrt();
            if norm < 1e-12 {
                let (values, s) = tridiagonal_eigen(&alpha, &beta)?;
                return Ok(top_ritz_pairs(&basis, &values, &s, count));
            }
            b = 0.0;
            v = wv.iter().map(|x| x / norm).collect();
        } else {
            v = wv.iter().map(|x| x / b).collect();
        }
        beta.push(b);
    }
}

fn top_ritz_pairs(
    basis: &[Vec<f64>],
    values: &[f64],
    s: &Mat<f64>,
    count: usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let m = basis.len();
    let n = basis[0].len();
    let mut out_values = vec![];
    let mut out_vectors = vec![];
    for j in 0..count.min(m) {
        let col = m - 1 - j;
        let mut x = vec![0.0; n];
        for (k, q) in basis.iter().enumerate() {
            axpy(s[(k, col)], q, &mut x);
        }
        out_values.push(values[col]);
        out_vectors.push(x);
    }
    (out_values, out_vectors)
}

/// Eigen-decomposition of the symmetric tridiagonal T (ascending).
fn tridiagonal_eigen(alpha: &[f64], beta: &[f64]) -> Result<(Vec<f64>, Mat<f64>)> {
    let m = alpha.len();
    let t = Mat::<f64>::from_fn(m, m, |i, j| {
        if i == j {
            alpha[i]
        } else if i + 1 == j {
            beta[i]
        } else if j + 1 == i {
            beta[j]
        } else {
            0.0
        }
    });
    symmetric_eigen(&t)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(c: f64, x: &[f64], y: &mut [f64]) {
    for (a, b) in y.iter_mut().zip(x) {
        *a += c * b;
    }
}

fn normalize(v: &mut [f64]) {
    let s = 1.0 / dot(v, v).sqrt();
    v.iter_mut().for_each(|x| *x *= s);
}

/// Landmark mode: the one-shot Nyström embedding from the m × n rows R(landmark, ·).
/// With C = W(L, ·) and A = W(L, L): degrees d = Cᵀ A⁺ C 1, C̃ = C D^−½, Ã = D_L^−½ A D_L^−½,
/// G = Ã^+½ C̃ (m × n) so that N ≈ Gᵀ G; from G Gᵀ = Q Λ Qᵀ the eigenvectors of N are
/// E = Gᵀ Q Λ^−½, hence Y = Λ^½ E = Gᵀ Q.
pub fn embed_landmarks(
    rows: &[f64],
    sources: &[u32],
    n: usize,
    sigma: f64,
    dims: usize,
    progress: &mut Progress,
) -> Result<Embedding> {
    let m = sources.len();
    let dims = dims.min(m);
    progress.report(0.0, "affinity")?;
    let inv = if sigma > 0.0 {
        1.0 / (2.0 * sigma * sigma)
    } else {
        0.0
    };
    let mut c = Mat::<f64>::from_fn(m, n, |a, x| {
        let r = rows[a * n + x];
        (-r * r * inv).exp()
    });
    let a = Mat::<f64>::from_fn(m, m, |i, j| c[(i, sources[j] as usize)]);
    let a_pinv = pseudo_inverse_power(&a, -1.0)?;
    // d = Cᵀ (A⁺ (C 1))
    let c1: Vec<f64> = (0..m).map(|i| (0..n).map(|x| c[(i, x)]).sum()).collect();
    let t: Vec<f64> = (0..m)
        .map(|i| (0..m).map(|j| a_pinv[(i, j)] * c1[j]).sum())
        .collect();
    let mut degree: Vec<f64> = (0..n)
        .map(|x| (0..m).map(|i| c[(i, x)] * t[i]).sum())
        .collect();
    if let Some(x) = degree.iter().position(|d| !d.is_finite()) {
        return Err(Error::numerical(format!(
            "affinity: the Nyström degree of vertex {x} is not finite ({}; σ {sigma:e})",
            degree[x]
        )));
    }
    if degree.iter().all(|d| *d <= 0.0) {
        return Err(Error::numerical(
            "affinity: the Nyström degrees are all non-positive",
        ));
    }
    // The low-rank form can leave a degree below its true value, even at or below 0, far from
    // every landmark (or at a landmark whose affinity to itself the carried-back metric had
    // lost). A true degree Σ_y W(x, y) is at least W(x, x) = 1, so that is the floor. Not the
    // smallest positive degree, as before: on a metric flattened into one plateau (σ tiny)
    // with a far part, that was a denormal (4e-309 on PSB vase 365, 2e-320 on table 146), its
    // 1/√d above 1e154, the product of two such scales below overflowed to ∞, and 0 · ∞ gave
    // NaN coordinates. Floored at 1 a vertex's scale is at most 1.
    degree.iter_mut().for_each(|d| *d = d.max(DEGREE_FLOOR));
    let scale: Vec<f64> = degree.iter().map(|d| 1.0 / d.sqrt()).collect();
    // C̃ = D_L^−½ C D^−½ (both the landmark and the column vertex's degree).
    for x in 0..n {
        for i in 0..m {
            c[(i, x)] *= scale[sources[i] as usize] * scale[x];
        }
    }
    progress.report(0.5, "embedding")?;
    let a_scaled = Mat::<f64>::from_fn(m, m, |i, j| {
        a[(i, j)] * scale[sources[i] as usize] * scale[sources[j] as usize]
    });
    let half = pseudo_inverse_power(&a_scaled, -0.5)?;
    let g = &half * &c; // m × n
    let ggt = &g * g.transpose();
    let (values, q) = symmetric_eigen(&ggt)?;
    let picked: Vec<usize> = (0..dims).map(|j| m - 1 - j).collect();
    let lambda: Vec<f64> = picked.iter().map(|&j| values[j]).collect();
    let qk = Mat::<f64>::from_fn(m, dims, |i, j| q[(i, picked[j])]);
    let y = g.transpose() * &qk; // n × dims
    progress.report(1.0, "embedding")?;
    let mut coords = vec![0.0; n * dims];
    for x in 0..n {
        for j in 0..dims {
            coords[x * dims + j] = y[(x, j)];
        }
    }
    let emb = Embedding {
        n,
        dims,
        coords,
        eigenvalues: lambda,
    };
    check_embedding(&emb)?;
    Ok(emb)
}

/// A^p on the span of A's eigenvalues above `NYSTROM_RCOND` × the largest (0 elsewhere).
fn pseudo_inverse_power(a: &Mat<f64>, p: f64) -> Result<Mat<f64>> {
    let m = a.nrows();
    let (values, u) = symmetric_eigen(a)?;
    let largest = values.iter().fold(0.0f64, |x, v| x.max(v.abs()));
    let keep: Vec<Option<f64>> = values
        .iter()
        .map(|&l| (l > NYSTROM_RCOND * largest).then(|| l.powf(p)))
        .collect();
    Ok(Mat::<f64>::from_fn(m, m, |i, j| {
        (0..m)
            .filter_map(|k| keep[k].map(|f| u[(i, k)] * f * u[(j, k)]))
            .sum()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// R of points on a line in two tight groups far apart.
    fn two_groups(n: usize) -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..n)
            .map(|i| {
                if i < n / 2 {
                    i as f64 * 0.01
                } else {
                    10.0 + i as f64 * 0.01
                }
            })
            .collect();
        let rows = (0..n * n).map(|k| (x[k / n] - x[k % n]).abs()).collect();
        (x, rows)
    }

    #[test]
    fn dense_and_lanczos_agree_and_are_eigenpairs() {
        let n = 500;
        // A smooth kernel on one line of points (connected: λ = 1 is simple), many distinct
        // eigenvalues.
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.02).collect();
        let rows: Vec<f64> = (0..n * n).map(|k| (x[k / n] - x[k % n]).abs()).collect();
        let sigma = 1.5;
        let w = CutAffinity::new(&rows, n, sigma, usize::MAX).unwrap();
        let (dv, de) = dense_top_eigenpairs(&w, 4).unwrap();
        let (lv, le) = lanczos_top_eigenpairs(&w, 4, usize::MAX, &mut Progress::none()).unwrap();
        for j in 0..4 {
            assert!((dv[j] - lv[j]).abs() < 1e-9, "{dv:?} {lv:?}");
            let mut y = vec![0.0; n];
            w.apply(&le[j], &mut y);
            let res: f64 = y
                .iter()
                .zip(&le[j])
                .map(|(a, b)| (a - lv[j] * b).powi(2))
                .sum();
            assert!(res.sqrt() < 1e-7);
            let c = dot(&de[j], &le[j]).abs();
            assert!((c - 1.0).abs() < 1e-6, "vector {j}: |cos| {c}");
        }
        // The top eigenvalue of a normalised affinity is 1 (eigenvector Σ^½ 1).
        assert!((lv[0] - 1.0).abs() < 1e-10);
    }

    #[test]
    fn two_groups_separate_in_exact_and_landmark_embeddings() {
        let n = 60;
        let (_, rows) = two_groups(n);
        let sigma = 1.0;
        let e = embed_exact(&rows, n, sigma, 2, usize::MAX, &mut Progress::none()).unwrap();
        // Two disconnected blocks: eigenvalue 1 twice, and the embedding is constant per group.
        assert!((e.eigenvalues[1] - 1.0).abs() < 1e-9);
        let side = |emb: &Embedding, i: usize| emb.row(i).to_vec();
        let d = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
        assert!(d(&side(&e, 0), &side(&e, 29)) < 1e-3 * d(&side(&e, 0), &side(&e, 30)));
        // Landmark mode with 6 landmarks, 3 per group.
        let lm = [0u32, 14, 29, 30, 45, 59];
        let lrows: Vec<f64> = lm
            .iter()
            .flat_map(|&s| rows[s as usize * n..(s as usize + 1) * n].to_vec())
            .collect();
        let e = embed_landmarks(&lrows, &lm, n, sigma, 2, &mut Progress::none()).unwrap();
        assert!(d(&side(&e, 3), &side(&e, 27)) < 1e-3 * d(&side(&e, 3), &side(&e, 40)));
    }

    #[test]
    fn nystrom_with_all_points_as_landmarks_reproduces_the_uncut_spectrum() {
        let n = 40;
        let x: Vec<f64> = (0..n)
            .map(|i| (i as f64 * 0.37).sin() * 3.0 + i as f64 * 0.1)
            .collect();
        let rows: Vec<f64> = (0..n * n).map(|k| (x[k / n] - x[k % n]).abs()).collect();
        let sources: Vec<u32> = (0..n as u32).collect();
        let sigma = 0.8;
        let e = embed_landmarks(&rows, &sources, n, sigma, 3, &mut Progress::none()).unwrap();
        // Reference: dense N of the uncut kernel.
        let w = |i: usize, j: usize| (-(x[i] - x[j]).powi(2) / (2.0 * sigma * sigma)).exp();
        let deg: Vec<f64> = (0..n).map(|i| (0..n).map(|j| w(i, j)).sum()).collect();
        let nm = Mat::<f64>::from_fn(n, n, |i, j| w(i, j) / (deg[i] * deg[j]).sqrt());
        let (values, _) = symmetric_eigen(&nm).unwrap();
        // Exact but for the directions the pseudo-inverse drops (below 1e-2 of the largest).
        for j in 0..3 {
            assert!(
                (e.eigenvalues[j] - values[n - 1 - j]).abs() < 1e-4,
                "{:?} vs {}",
                e.eigenvalues,
                values[n - 1 - j]
            );
        }
    }

    #[test]
    fn default_sigma_scales_with_r() {
        let (_, rows) = two_groups(50);
        let sources: Vec<u32> = (0..50).collect();
        let ones = vec![1.0; 50];
        let s1 = default_sigma(&rows, &sources, &ones, 50);
        let scaled: Vec<f64> = rows.iter().map(|r| 10.0 * r).collect();
        let s10 = default_sigma(&scaled, &sources, &ones, 50);
        assert!(s1 > 0.0 && ((s10 / s1) - 10.0).abs() < 1e-9);
        assert_eq!(default_sigma(&[0.0; 9], &[0, 1, 2], &[1.0; 3], 3), 0.0);
    }

    #[test]
    fn weighted_median_counts_each_value_by_its_weight() {
        // Equal weights: the plain median, element len/2 of the sorted values.
        let mut even = vec![(4.0, 2.0), (1.0, 2.0), (3.0, 2.0), (2.0, 2.0)];
        assert_eq!(weighted_median(&mut even), Some(3.0));
        let mut odd = vec![(5.0, 1.0), (1.0, 1.0), (3.0, 1.0)];
        assert_eq!(weighted_median(&mut odd), Some(3.0));
        // A heavy small value pulls the median down, a heavy large one up.
        let mut low = vec![(1.0, 10.0), (2.0, 1.0), (3.0, 1.0), (4.0, 1.0)];
        assert_eq!(weighted_median(&mut low), Some(1.0));
        let mut high = vec![(1.0, 1.0), (2.0, 1.0), (3.0, 1.0), (4.0, 5.0)];
        assert_eq!(weighted_median(&mut high), Some(4.0));
        assert_eq!(weighted_median(&mut []), None);
    }

    #[test]
    fn default_sigma_weights_each_source_row_by_the_vertices_it_stands_for() {
        // Two landmark rows over 5 vertices: the first row's entries are all 1, the second's
        // all 3. Standing for 4 vertices against 1, the first decides the median.
        let n = 5;
        let sources = [0u32, 1];
        let rows: Vec<f64> = (0..2 * n)
            .map(|i| match (i / n, i % n) {
                (a, x) if sources[a] as usize == x => 0.0,
                (0, _) => 1.0,
                _ => 3.0,
            })
            .collect();
        let half = DEFAULT_SIGMA_FRACTION;
        assert_eq!(default_sigma(&rows, &sources, &[4.0, 1.0], n), half * 1.0);
        assert_eq!(default_sigma(&rows, &sources, &[1.0, 4.0], n), half * 3.0);
    }

    /// Where the cutoff removes nothing (every pair within a group inside 2σ, the groups e^−200
    /// apart), the cut and the uncut kernels are the same and the width is σ itself.
    #[test]
    fn kernel_width_is_sigma_where_the_cutoff_removes_nothing() {
        let n = 40;
        let (_, rows) = two_groups(n);
        let sources: Vec<u32> = (0..n as u32).collect();
        let sigma = 0.5; // within a group R ≤ 0.2 < 2σ; across R ≈ 10
        let width = landmark_kernel_width(&rows, &sources, &vec![1.0; n], n, sigma).unwrap();
        assert_eq!(width, sigma);
    }

    /// Evenly spaced points on a line, where 2σ cuts most pairs: the calibrated width is
    /// smaller than σ, and the uncut kernel's spectrum there is nearer the cut one's than at σ.
    /// A landmark left out of the block gives its weight to its nearest kept one.
    #[test]
    fn kernel_width_matches_the_cut_spectrum_on_the_block() {
        let n = 300;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let rows: Vec<f64> = (0..n * n).map(|k| (x[k / n] - x[k % n]).abs()).collect();
        let sources: Vec<u32> = (0..n as u32).collect();
        let weights = vec![1.0; n];
        let sigma = 0.1;
        let width = landmark_kernel_width(&rows, &sources, &weights, n, sigma).unwrap();
        let (block, cell) = calibration_block(&rows, &sources, &weights, n);
        assert_eq!(cell.len(), CALIBRATION_LANDMARKS);
        assert_eq!(cell.iter().sum::<f64>(), n as f64);
        let count = CALIBRATION_EIGENVALUES;
        let cut = block_spectrum(&block, &cell, sigma, true, count).unwrap();
        let off = |w: f64| -> f64 {
            let e = block_spectrum(&block, &cell, w, false, count).unwrap();
            e.iter().zip(&cut).map(|(a, b)| (a - b).powi(2)).sum()
        };
        println!(
            "width {:.2} σ: mismatch {:.2e}, at σ {:.2e}",
            width / sigma,
            off(width),
            off(sigma)
        );
        assert!(width < sigma && width >= 0.5 * sigma, "{width}");
        assert!(off(width) < 0.5 * off(sigma));
        for f in [0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
            assert!(off(width) <= off(f * sigma) + 1e-15, "{f}");
        }
    }
}
