//! The Fiedler profile of one connected component and the cuts chosen on it — steps 3 to 8 of
//! the Fiedler paper's algorithm (Sect. 3.4, Fig. 8): sort the Fiedler vector, take absolute
//! second differences d_i = |2u'_i − u'_{i−1} − u'_{i+1}| (step 5), smooth them with a moving
//! average (step 6), pick the k − 1 largest local maxima (step 7) and put thresholds at the
//! sorted Fiedler values there (step 8). Or take thresholds from the caller (the paper's
//! interactive mode, Fig. 1b/1c).

use crate::error::{Error, Result};

#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Local vertex ids in increasing Fiedler value (ties by id): the paper's re-labelling V.
    pub order: Vec<u32>,
    /// The sorted Fiedler vector u'_2.
    pub sorted: Vec<f64>,
    /// |second differences| of `sorted` (0 at both ends), the paper's d.
    pub second_diff: Vec<f64>,
    /// Moving average of `second_diff` over `window` samples, the paper's d'.
    pub filtered: Vec<f64>,
    /// Window of the moving average, in vertices.
    pub window: usize,
}

/// Cut positions in the sorted order and the thresholds there, ascending: a vertex with
/// Fiedler value u is in band #{j : thresholds[j] ≤ u}.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Cuts {
    pub positions: Vec<usize>,
    pub thresholds: Vec<f64>,
}

/// Window in vertices for a fraction of the component's size; at least 1.
pub fn window_vertices(n: usize, fraction: f64) -> usize {
    ((fraction * n as f64).round() as usize).max(1)
}

/// How step 6 low-passes the second differences.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ProfileFilter {
    /// The paper as written: moving average of the absolute second differences |d|.
    #[default]
    AbsoluteThenAverage,
    /// Absolute value of the signed second differences averaged under a triangular window
    /// (two box filters of half the window): |u'_{i+h} − 2u'_i + u'_{i−h}| / h² with
    /// h = window/2, the second difference at the scale of the window. The steps of a finely
    /// sampled steep stretch (a tube's rings: +jump, −jump) cancel instead of adding up, so the
    /// peaks sit where the slope of the sorted vector changes — the ends of a neck. The paper's
    /// filter instead peaks where the sorted vector is steep (|d| grows with the jumps), i.e.
    /// at the narrowest isolines; this one is also drawn to the tips of protrusions, where
    /// isolines shrink to a point, so it is an option, not the default.
    AverageThenAbsolute,
}

pub fn profile(fiedler: &[f64], window: usize, filter: ProfileFilter) -> Profile {
    let n = fiedler.len();
    let mut order: Vec<u32> = (0..n as u32).collect();
    // total_cmp: a deterministic order even if a value were NaN; ties keep the lower id first.
    order.sort_by(|&a, &b| {
        fiedler[a as usize]
            .total_cmp(&fiedler[b as usize])
            .then(a.cmp(&b))
    });
    let sorted: Vec<f64> = order.iter().map(|&v| fiedler[v as usize]).collect();
    let second_diff = second_differences(&sorted);
    let filtered = match filter {
        ProfileFilter::AbsoluteThenAverage => moving_average(&second_diff, window),
        ProfileFilter::AverageThenAbsolute => scaled_second_differences(&sorted, window),
    };
    Profile {
        order,
        sorted,
        second_diff,
        filtered,
        window,
    }
}

/// Step 5: d_i = |2u'_i − u'_{i−1} − u'_{i+1}|, zero at the two ends where it is undefined.
pub fn second_differences(sorted: &[f64]) -> Vec<f64> {
    signed_second_differences(sorted)
        .into_iter()
        .map(f64::abs)
        .collect()
}

/// 2u'_i − u'_{i−1} − u'_{i+1} with its sign, zero at the ends.
pub fn signed_second_differences(sorted: &[f64]) -> Vec<f64> {
    let n = sorted.len();
    let mut d = vec![0.0; n];
    for i in 1..n.saturating_sub(1) {
        d[i] = 2.0 * sorted[i] - sorted[i - 1] - sorted[i + 1];
    }
    d
}

/// |u'_{i+h} − 2u'_i + u'_{i−h}| / h², h = window/2 (at least 1), indices clamped at the ends:
/// the signed second differences convolved with a triangle of half-width h, normalised.
pub fn scaled_second_differences(sorted: &[f64], window: usize) -> Vec<f64> {
    let n = sorted.len();
    let h = (window / 2).max(1);
    let scale = 1.0 / (h * h) as f64;
    (0..n)
        .map(|i| {
            let (lo, hi) = (sorted[i.saturating_sub(h)], sorted[(i + h).min(n - 1)]);
            ((hi - sorted[i]) - (sorted[i] - lo)).abs() * scale
        })
        .collect()
}

/// Step 6: centred moving average over `window` samples (window/2 on each side), averaging
/// only the samples that exist near the ends.
pub fn moving_average(d: &[f64], window: usize) -> Vec<f64> {
    let n = d.len();
    let half = window / 2;
    let mut prefix = vec![0.0; n + 1];
    for i in 0..n {
        prefix[i + 1] = prefix[i] + d[i];
    }
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(n);
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Step 7: up to `count` local maxima of the filtered differences, each at least `window`
/// samples from the ends and from every maximum already taken (so that every band holds at
/// least `window` vertices), chosen by decreasing *prominence* — the height of a peak above the
/// higher of the two lowest points separating it from a higher peak. "Each t_i is a subsequent
/// (local) maximum" taken by height alone puts several cuts on the noisy plateau of one long
/// neck (its ripples are all high); by prominence a second cut needs a valley between, i.e.
/// another neck. Returned ascending.
pub fn largest_separated_maxima(filtered: &[f64], window: usize, count: usize) -> Vec<usize> {
    let mut chosen: Vec<usize> = ranked_peaks(filtered, window)
        .into_iter()
        .take(count)
        .map(|p| p.position)
        .collect();
    chosen.sort_unstable();
    chosen
}

/// A candidate cut: a local maximum of the filtered differences and its prominence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Index into the sorted profile.
    pub position: usize,
    pub prominence: f64,
}

/// Every candidate cut in the order the automatic cuts take them (see
/// `largest_separated_maxima`): local maxima at least `window` samples from the ends, by
/// decreasing prominence (then height, then position), each at least `window` samples from
/// every one before it; the first k − 1 are the cuts for k segments.
pub fn ranked_peaks(filtered: &[f64], window: usize) -> Vec<Peak> {
    let n = filtered.len();
    let w = window.max(1);
    if n < 3 || n <= 2 * w {
        return vec![];
    }
    // The admissible stretch: peaks and their bases are looked for inside it only, so the
    // profile's ends (tips of protrusions, where isolines shrink) do not shape prominences.
    let (lo, hi) = (w, n - w);
    let f = &filtered[lo..hi];
    let peaks: Vec<usize> = (0..f.len())
        .filter(|&i| {
            let left = i == 0 || f[i] > f[i - 1];
            let right = i + 1 == f.len() || f[i] >= f[i + 1];
            left && right && f[i] > 0.0
        })
        .collect();
    let prominence = prominences(f, &peaks);
    let mut order: Vec<usize> = (0..peaks.len()).collect();
    order.sort_by(|&a, &b| {
        prominence[b]
            .total_cmp(&prominence[a])
            .then(f[peaks[b]].total_cmp(&f[peaks[a]]))
            .then(peaks[a].cmp(&peaks[b]))
    });
    let mut chosen: Vec<Peak> = Vec::new();
    for k in order {
        let c = peaks[k] + lo;
        if chosen.iter().all(|p| p.position.abs_diff(c) >= w) {
            chosen.push(Peak {
                position: c,
                prominence: prominence[k],
            });
        }
    }
    chosen
}

/// Topographic prominence of each peak of `f` (as scipy.signal.peak_prominences): the peak's
/// height minus the higher of the minima of `f` between it and the nearest strictly higher
/// sample on each side (or the end of `f` when there is none). Sparse-table range minima and
/// monotone stacks make it O(n log n).
pub fn prominences(f: &[f64], peaks: &[usize]) -> Vec<f64> {
    let n = f.len();
    if n == 0 {
        return vec![];
    }
    let mut table = vec![f.to_vec()];
    let mut span = 1;
    while 2 * span <= n {
        let prev = table.last().unwrap();
        let next: Vec<f64> = (0..=n - 2 * span)
            .map(|i| prev[i].min(prev[i + span]))
            .collect();
        table.push(next);
        span *= 2;
    }
    let range_min = |a: usize, b: usize| -> f64 {
        // inclusive a..=b
        let len = b - a + 1;
        let level = (usize::BITS - 1 - len.leading_zeros()) as usize;
        table[level][a].min(table[level][b + 1 - (1 << level)])
    };
    let nearest_higher = |indices: &mut dyn Iterator<Item = usize>| -> Vec<Option<usize>> {
        let mut out = vec![None; n];
        let mut stack: Vec<usize> = Vec::new();
        for i in indices {
            while let Some(&top) = stack.last() {
                if f[top] <= f[i] {
                    stack.pop();
                } else {
                    break;
                }
            }
            out[i] = stack.last().copied();
            stack.push(i);
        }
        out
    };
    let left = nearest_higher(&mut (0..n));
    let right = nearest_higher(&mut (0..n).rev());
    peaks
        .iter()
        .map(|&p| {
            let left_base = range_min(left[p].map_or(0, |l| l + 1), p);
            let right_base = range_min(p, right[p].map_or(n - 1, |r| r - 1));
            f[p] - left_base.max(right_base)
        })
        .collect()
}

/// Step 8: thresholds at the sorted Fiedler values of the cut positions. Each position is
/// first moved to the largest jump of the sorted vector within a quarter window of the peak,
/// and the threshold put in the middle of that jump: vertices with (nearly) equal Fiedler
/// values — one isoline, e.g. a ring of a symmetric tube — then never straddle a cut, and
/// round-off cannot move a vertex across it. When every jump within reach is a tie (round-off
/// inside an isoline longer than half a window, e.g. the ring at a pinch: a non-manifold
/// vertex joining two tubes), the cut moves on to the nearer end of that isoline. A quarter
/// window keeps cuts apart by at least half a window, so no band is empty (a band that an
/// isoline's end leaves without a face is merged later).
pub fn automatic_cuts(p: &Profile, count: usize) -> Cuts {
    cuts_at_peaks(p, &largest_separated_maxima(&p.filtered, p.window, count))
}

/// Step 8 at given peak positions (ascending), as `automatic_cuts` places them.
pub fn cuts_at_peaks(p: &Profile, peaks: &[usize]) -> Cuts {
    // At least one step: on a tiny profile the peak of |d| can sit on either side of its jump.
    let reach = (p.window / 4).max(1);
    let n = p.sorted.len();
    let jump = |i: usize| p.sorted[i] - p.sorted[i - 1];
    // Jumps up to this are round-off between (nearly) equal values: one isoline.
    let tie = match (p.sorted.first(), p.sorted.last()) {
        (Some(lo), Some(hi)) => 1e-9 * (hi - lo),
        _ => 0.0,
    };
    let mut positions: Vec<usize> = peaks
        .iter()
        .map(|&peak| {
            let (lo, hi) = (peak.saturating_sub(reach).max(1), (peak + reach).min(n - 1));
            // Largest jump; among equal jumps the one nearest the peak, then the earlier.
            let best = (lo..=hi)
                .max_by(|&a, &b| {
                    jump(a)
                        .total_cmp(&jump(b))
                        .then(b.abs_diff(peak).cmp(&a.abs_diff(peak)))
                        .then(b.cmp(&a))
                })
                .unwrap_or(peak);
            if jump(best) > tie {
                return best;
            }
            // Inside an isoline: its nearer end (then the larger jump, then the earlier).
            let left = (1..best).rev().find(|&i| jump(i) > tie);
            let right = (best + 1..n).find(|&i| jump(i) > tie);
            [left, right]
                .into_iter()
                .flatten()
                .min_by(|&a, &b| {
                    a.abs_diff(peak)
                        .cmp(&b.abs_diff(peak))
                        .then(jump(b).total_cmp(&jump(a)))
                        .then(a.cmp(&b))
                })
                .unwrap_or(best)
        })
        .collect();
    // Two peaks a window apart can only snap onto the same jump when the window is 1 vertex,
    // or onto the same end of an isoline.
    positions.sort_unstable();
    positions.dedup();
    let thresholds = positions
        .iter()
        .map(|&i| 0.5 * (p.sorted[i - 1] + p.sorted[i]))
        .collect();
    Cuts {
        positions,
        thresholds,
    }
}

/// Checks caller-given thresholds: finite, strictly increasing.
pub fn validate_thresholds(thresholds: &[f64]) -> Result<()> {
    for (i, t) in thresholds.iter().enumerate() {
        if !t.is_finite() {
            return Err(Error::invalid_argument(format!(
                "thresholds[{i}] is not finite ({t})"
            )));
        }
        if i > 0 && *t <= thresholds[i - 1] {
            return Err(Error::invalid_argument(format!(
                "thresholds must be strictly increasing: thresholds[{i}] = {t} <= thresholds[{}] = {}",
                i - 1,
                thresholds[i - 1]
            )));
        }
    }
    Ok(())
}

/// The interactive mode: cuts at the caller's thresholds. Every band must hold a vertex.
pub fn given_cuts(p: &Profile, thresholds: &[f64], component: usize) -> Result<Cuts> {
    let positions: Vec<usize> = thresholds
        .iter()
        .map(|t| p.sorted.partition_point(|u| u < t))
        .collect();
    let n = p.sorted.len();
    for (j, &pos) in positions.iter().enumerate() {
        let prev = if j == 0 { 0 } else { positions[j - 1] };
        if pos == prev || pos == n {
            let (lo, hi) = (p.sorted[0], p.sorted[n - 1]);
            return Err(Error::invalid_argument(format!(
                "thresholds[{j}] = {} leaves a band empty in component {component}, whose Fiedler values lie in [{lo:e}, {hi:e}]",
                thresholds[j]
            )));
        }
    }
    Ok(Cuts {
        positions,
        thresholds: thresholds.to_vec(),
    })
}

/// Band of a Fiedler value.
pub fn band(thresholds: &[f64], u: f64) -> u32 {
    thresholds.partition_point(|t| *t <= u) as u32
}

/// The automatic k's floor: only peaks at least this many times `peak_level` prominent can be
/// necks.
pub const PEAK_FLOOR: f64 = 1.0;
/// The automatic k's gap: the necks are the ranked peaks before the largest relative drop of
/// prominence (among the peaks above the floor), when that drop is at least this ratio.
/// Measured (unit and cotangent weights, window 0.05), prominence over `peak_level`: the necks
/// of generated bead chains and dumbbells 1.8–9.9, their other peaks at most 0.6 (drop ≥ 3.4);
/// a sphere's peaks 1.8, 0.95, … (drop 1.85: k = 1); the knight 3.5 then 0.47 (unit; cotangent
/// 4.6, 2.7, 1.0, 0.4), the bunny 2.3 then 0.73, the camel's head 0.98 (unit; cotangent 2.2,
/// 1.2, 0.35).
pub const NECK_GAP: f64 = 2.0;

/// The scale prominences are measured against: the mean of the filtered differences over the
/// admissible stretch (`window` samples in from each end), 0 when there is none. Dividing by it
/// makes the rule free of the Fiedler vector's normalisation and of the mesh's resolution.
pub fn peak_level(filtered: &[f64], window: usize) -> f64 {
    let (n, w) = (filtered.len(), window.max(1));
    if n <= 2 * w {
        return 0.0;
    }
    filtered[w..n - w].iter().sum::<f64>() / (n - 2 * w) as f64
}

/// The automatic k's rule (k = 1 + this): of the ranked peaks whose prominence is at least
/// `PEAK_FLOOR` × `level`, those before the largest ratio between one peak's prominence and the
/// next one's (the next may be below the floor; none counts as 0), provided that ratio is at
/// least `NECK_GAP`; otherwise none. Prominences separate necks from ripples by their gap
/// rather than by a fixed height, because a chain's outer necks stand lower than its inner
/// ones (the sorted Fiedler vector is flatter towards its ends).
pub fn automatic_cut_count(peaks: &[Peak], level: f64) -> usize {
    let candidates = peaks
        .iter()
        .take_while(|p| p.prominence > 0.0 && p.prominence >= PEAK_FLOOR * level)
        .count();
    let mut best = (0usize, 0.0f64);
    for i in 0..candidates {
        let next = peaks.get(i + 1).map_or(0.0, |p| p.prominence);
        let ratio = if next > 0.0 {
            peaks[i].prominence / next
        } else {
            f64::INFINITY
        };
        if ratio > best.1 {
            best = (i + 1, ratio);
        }
    }
    if best.1 >= NECK_GAP { best.0 } else { 0 }
}
