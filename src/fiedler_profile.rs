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

pub fn profile(fiedler: &[f64], window: usize) -> Profile {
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
    let filtered = moving_average(&second_diff, window);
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
    let n = sorted.len();
    let mut d = vec![0.0; n];
    for i in 1..n.saturating_sub(1) {
        d[i] = (2.0 * sorted[i] - sorted[i - 1] - sorted[i + 1]).abs();
    }
    d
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

/// Step 7: up to `count` local maxima of the filtered differences, largest first, each at least
/// `window` samples from the ends and from every maximum already taken — so that every band
/// holds at least `window` vertices and one neck is not cut twice. Returned ascending.
pub fn largest_separated_maxima(filtered: &[f64], window: usize, count: usize) -> Vec<usize> {
    let n = filtered.len();
    if n < 3 || count == 0 {
        return vec![];
    }
    let mut candidates: Vec<usize> = (window.max(1)..n.saturating_sub(window.max(1)))
        .filter(|&i| {
            let left = i == 0 || filtered[i] > filtered[i - 1];
            let right = i + 1 == n || filtered[i] >= filtered[i + 1];
            left && right && filtered[i] > 0.0
        })
        .collect();
    candidates.sort_by(|&a, &b| filtered[b].total_cmp(&filtered[a]).then(a.cmp(&b)));
    let mut chosen: Vec<usize> = Vec::new();
    for c in candidates {
        if chosen.len() == count {
            break;
        }
        if chosen.iter().all(|&p| p.abs_diff(c) >= window) {
            chosen.push(c);
        }
    }
    chosen.sort_unstable();
    chosen
}

/// Step 8: thresholds at the sorted Fiedler values of the cut positions. Each position is
/// first moved to the largest jump of the sorted vector within a quarter window of the peak,
/// and the threshold put in the middle of that jump: vertices with (nearly) equal Fiedler
/// values — one isoline, e.g. a ring of a symmetric tube — then never straddle a cut, and
/// round-off cannot move a vertex across it. A quarter window keeps cuts apart by at least
/// half a window, so no band is empty.
pub fn automatic_cuts(p: &Profile, count: usize) -> Cuts {
    let peaks = largest_separated_maxima(&p.filtered, p.window, count);
    let reach = p.window / 4;
    let n = p.sorted.len();
    let jump = |i: usize| p.sorted[i] - p.sorted[i - 1];
    let positions: Vec<usize> = peaks
        .iter()
        .map(|&peak| {
            let (lo, hi) = (peak.saturating_sub(reach).max(1), (peak + reach).min(n - 1));
            // Largest jump; among equal jumps the one nearest the peak, then the earlier.
            (lo..=hi)
                .max_by(|&a, &b| {
                    jump(a)
                        .total_cmp(&jump(b))
                        .then(b.abs_diff(peak).cmp(&a.abs_diff(peak)))
                        .then(b.cmp(&a))
                })
                .unwrap_or(peak)
        })
        .collect();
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
