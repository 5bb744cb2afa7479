//! The evidence of a GCF segmentation's segment count: the spectrum of the embedding's N
//! (eq. 3.12 ff.) and its largest eigengap, per component. The automatic count itself (k = 0)
//! over-segments into [`AUTO_OVERSEGMENT`] clusters and merges them across the boundaries that
//! are not concave creases (`segmentation::concave_merge::AUTOMATIC_MERGE`): on PSB's
//! development meshes the eigengap stops at the coarsest split (a body and its limbs as two or
//! three parts; docs/quality.md), the minima rule at the parts people cut.

/// The clusters an automatic segmentation starts from, per component (at most its vertex
/// count): more than the parts people cut on most shapes (PSB's humans: 7.3 on average, 2–13
/// per category), so that the merge, which only joins, can reach their count.
pub const AUTO_OVERSEGMENT: usize = 15;

/// The automatic k's largest answer: k is chosen among 2 … `AUTO_K_MAX`, so the embedding's
/// `AUTO_K_MAX + 1` largest eigenvalues are computed (whatever k).
pub const AUTO_K_MAX: usize = 10;
/// Eigenvalues are clamped to [`AUTO_K_EPSILON`, 1 − `AUTO_K_EPSILON`] before their log-odds
/// are taken: closer to 0 or 1 the odds measure round-off (and the Nyström extension drops
/// directions below 1e-2 of the largest, `spectral_embedding::NYSTROM_RCOND`, anyway).
pub const AUTO_K_EPSILON: f64 = 0.01;

/// The evidence of one component's k: the largest eigenvalues of its N and the k they give.
#[derive(Clone, Debug, PartialEq)]
pub struct GcfComponentSpectrum {
    /// Vertices of the component.
    pub n_vertices: usize,
    /// The `AUTO_K_MAX + 1` largest eigenvalues of N = Σ^−½ W Σ^−½ (eq. 3.12 ff.), largest
    /// first (fewer on a component of fewer vertices, or landmarks, or with `dims` larger).
    pub eigenvalues: Vec<f64>,
    /// The k in 2 ..= `AUTO_K_MAX` with the largest eigengap ([`automatic_k`]), as evidence.
    pub eigengap_k: usize,
    /// With k = 0, the segments the automatic count left this component; 0 when k was given
    /// (the count comes from merging an over-segmentation, which a given k does not run).
    pub automatic_k: usize,
    /// The clusters k-means was asked for here: the given k (or, k = 0, `AUTO_OVERSEGMENT`)
    /// capped at the vertex count. Clusters that label no face are merged afterwards.
    pub k: usize,
}

fn log_odds(lambda: f64) -> f64 {
    let l = lambda.clamp(AUTO_K_EPSILON, 1.0 - AUTO_K_EPSILON);
    (l / (1.0 - l)).ln()
}

/// The gap after each eigenvalue in log-odds: g_i = logit λ_i − logit λ_{i+1} (λ_{i+1} = 0
/// past the last one given), with logit λ = ln(λ / (1 − λ)) and λ clamped as
/// `AUTO_K_EPSILON` says. g_i = ln(λ_i / λ_{i+1}) + ln(μ_{i+1} / μ_i) with μ = 1 − λ the
/// eigenvalues of the normalised Laplacian I − N: the relative gap of the eigenvalues of N
/// where they are small plus the relative gap of the Laplacian's where those are small, so
/// one scale serves the spectra of the landmark embedding (eigenvalues falling towards 0 after
/// the parts) and of the cut exact affinity (k eigenvalues at 1, then a step down).
pub fn eigengaps(eigenvalues: &[f64]) -> Vec<f64> {
    (0..eigenvalues.len())
        .map(|i| {
            log_odds(eigenvalues[i]) - log_odds(eigenvalues.get(i + 1).copied().unwrap_or(0.0))
        })
        .collect()
}

/// The automatic k of a component of `n` vertices from the largest eigenvalues of its N,
/// largest first: the k in 2 ..= `AUTO_K_MAX` with the largest log-odds gap g_k
/// ([`eigengaps`]; the smallest such k on ties), at most n. The eigengap heuristic (von
/// Luxburg 2007, Sect. 8.3; Ng, Jordan and Weiss 2001) on the relative scale: k clusters that
/// the affinity separates give k eigenvalues near 1 and a drop after them. Never 1: a gap after
/// λ1 = 1 measures only how far λ2 is from 1, which the flow leaves anywhere between 0.4 and
/// 0.99 on shapes of two or more parts (measured on the generated ground truth), so "one
/// part" cannot be told from it; a caller who wants one segment asks for k = 1.
pub fn automatic_k(eigenvalues: &[f64], n: usize) -> usize {
    let gaps = eigengaps(eigenvalues);
    let last = AUTO_K_MAX.min(gaps.len());
    let mut best = (2usize, f64::NEG_INFINITY);
    for k in 2..=last {
        if gaps[k - 1] > best.1 {
            best = (k, gaps[k - 1]);
        }
    }
    best.0.min(n.max(1))
}
