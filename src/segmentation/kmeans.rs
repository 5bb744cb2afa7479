//! k-means clustering of the spectral embedding (paper Sec. 3.3.3: the clustering "in the
//! spectral embedding is easier and more robust than that in the original embedding").
//!
//! Lloyd's iterations from k-means++ seeds, several restarts, the lowest inertia kept; Hamerly's
//! bounds skip the distances that cannot change a label (the labels are Lloyd's). Each
//! restart is sequential with a fixed summation order (point index order) and an in-house
//! splitmix64 generator on its own seed, and restarts may run on several threads, so the result
//! is bit-for-bit a function of (points, k, restarts, seed), whatever the thread count.
//!
//! Why one file: the bounds are checked bit for bit against plain Lloyd iterations, which the
//! tests at its end keep beside them (the code itself is under 600 lines).

use crate::error::{Error, Result, try_vec};
use crate::progress::Progress;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A partition of the points: `labels[i]` in 0..count, where count = `centroids.len() / dim`.
#[derive(Clone, Debug, PartialEq)]
pub struct Clustering {
    pub labels: Vec<u32>,
    /// count × dim row-major; centroid c is the mean of the points labelled c.
    pub centroids: Vec<f64>,
    /// Sum over the points of the squared distance to their centroid.
    pub inertia: f64,
}

/// Lloyd iterations per run at most; well-separated data converges in a handful.
pub const MAX_ITERATIONS: usize = 300;

/// Lloyd's k-means with k-means++ seeding, `restarts` runs from a seeded deterministic RNG, the
/// best inertia kept (the first run wins ties); empty clusters are re-seeded with the farthest
/// point; a run stops when no label changes or after [`MAX_ITERATIONS`]. Points are row-major
/// n × dim. When k exceeds the number of distinct points, that many clusters are returned.
/// Labels are renumbered so that cluster ids increase with the smallest point index they
/// contain, which makes them independent of the seeding order.
pub fn kmeans(
    points: &[f64],
    n: usize,
    dim: usize,
    k: usize,
    restarts: usize,
    seed: u64,
    progress: &mut Progress,
) -> Result<Clustering> {
    kmeans_on_threads(points, n, dim, k, restarts, seed, 1, progress)
}

/// [`kmeans`] with its restarts shared among `threads` threads. The result is the same on any
/// thread count: each restart is sequential code on its own seed, and the lowest inertia wins
/// with the earliest restart among equals, as in the sequential loop. With several threads a
/// cancel is noticed between restarts; on one thread also between Lloyd iterations.
#[allow(clippy::too_many_arguments)]
pub fn kmeans_on_threads(
    points: &[f64],
    n: usize,
    dim: usize,
    k: usize,
    restarts: usize,
    seed: u64,
    threads: usize,
    progress: &mut Progress,
) -> Result<Clustering> {
    validate_points(points, n, dim)?;
    if n == 0 {
        return Ok(Clustering {
            labels: vec![],
            centroids: vec![],
            inertia: 0.0,
        });
    }
    if k == 0 {
        return Err(Error::invalid_argument("k-means needs k >= 1"));
    }
    let data = Points { x: points, n, dim };
    let k = k.min(n).min(u32::MAX as usize);
    let restarts = restarts.max(1);
    let best = if threads <= 1 {
        sequential_restarts(&data, k, restarts, seed, progress)?
    } else {
        parallel_restarts(&data, k, restarts, seed, threads.min(restarts), progress)?
    };
    Ok(renumber_by_first_point(&data, best))
}

fn sequential_restarts(
    data: &Points,
    k: usize,
    restarts: usize,
    seed: u64,
    progress: &mut Progress,
) -> Result<Run> {
    let share = |r: usize| r as f32 / restarts as f32;
    let mut best = progress.within(share(0), share(1), |p| {
        single_run(data, k, run_seed(seed, 0), p)
    })?;
    for r in 1..restarts {
        let run = progress.within(share(r), share(r + 1), |p| {
            single_run(data, k, run_seed(seed, r), p)
        })?;
        if run.inertia < best.inertia {
            best = run;
        }
    }
    Ok(best)
}

/// Restarts taken from a shared counter by `threads` threads (the caller's among them, which
/// reports progress); each thread keeps its best (inertia, restart), the best of those wins.
fn parallel_restarts(
    data: &Points,
    k: usize,
    restarts: usize,
    seed: u64,
    threads: usize,
    progress: &mut Progress,
) -> Result<Run> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let take_restarts = |keep_going: &dyn Fn() -> bool| -> Result<Option<(usize, Run)>> {
        let mut best: Option<(usize, Run)> = None;
        loop {
            if !keep_going() {
                stop.store(true, Ordering::Relaxed);
                return Err(Error::cancelled("k-means"));
            }
            let r = next.fetch_add(1, Ordering::Relaxed);
            if r >= restarts {
                return Ok(best);
            }
            let run = single_run(data, k, run_seed(seed, r), &mut Progress::none())
                .inspect_err(|_| stop.store(true, Ordering::Relaxed))?;
            done.fetch_add(1, Ordering::Relaxed);
            if best.as_ref().is_none_or(|(_, b)| run.inertia < b.inertia) {
                best = Some((r, run));
            }
        }
    };
    let progress = std::cell::RefCell::new(progress);
    let report = || {
        let f = done.load(Ordering::Relaxed) as f32 / restarts as f32;
        !stop.load(Ordering::Relaxed) && progress.borrow_mut().report(f, "k-means").is_ok()
    };
    let worker_keep_going = || !stop.load(Ordering::Relaxed);
    let (take_restarts, worker_keep_going) = (&take_restarts, &worker_keep_going);
    let bests = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..threads)
            .map(|_| scope.spawn(move || take_restarts(worker_keep_going)))
            .collect();
        let mut bests = vec![take_restarts(&report)];
        bests.extend(handles.into_iter().map(|h| {
            h.join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        }));
        bests
    });
    // A worker's own error, not the cancel it caused on the other threads.
    if let Some(e) = bests
        .iter()
        .filter_map(|b| b.as_ref().err())
        .min_by_key(|e| e.kind == crate::ErrorKind::Cancelled)
    {
        return Err(e.clone());
    }
    let mut winner: Option<(usize, Run)> = None;
    for (r, run) in bests.into_iter().flatten().flatten() {
        let better = winner
            .as_ref()
            .is_none_or(|(wr, w)| run.inertia < w.inertia || (run.inertia == w.inertia && r < *wr));
        if better {
            winner = Some((r, run));
        }
    }
    progress.borrow_mut().report(1.0, "k-means")?;
    Ok(winner.expect("restarts >= 1").1)
}

/// The in-house generator (Steele, Lea, Flood 2014): tiny, fast and good enough for seeding.
#[derive(Clone, Debug)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub(crate) fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Each restart gets its own well-mixed stream derived from the caller's seed.
fn run_seed(seed: u64, restart: usize) -> u64 {
    let mut mix = SplitMix64::new(seed ^ (restart as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    mix.next_u64()
}

struct Points<'a> {
    x: &'a [f64],
    n: usize,
    dim: usize,
}

impl Points<'_> {
    fn row(&self, i: usize) -> &[f64] {
        &self.x[i * self.dim..(i + 1) * self.dim]
    }
}

fn validate_points(points: &[f64], n: usize, dim: usize) -> Result<()> {
    let expected = n
        .checked_mul(dim)
        .ok_or_else(|| Error::invalid_argument("k-means: n × dim overflows"))?;
    if points.len() != expected {
        return Err(Error::invalid_argument(format!(
            "k-means: {} coordinates given for {n} points of dimension {dim}",
            points.len()
        )));
    }
    if let Some(i) = points.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid_argument(format!(
            "k-means: coordinate {} of point {} is not finite",
            i % dim.max(1),
            i / dim.max(1)
        )));
    }
    Ok(())
}

/// One restart's outcome, before renumbering. `count` clusters, some possibly empty.
struct Run {
    labels: Vec<u32>,
    centroids: Vec<f64>,
    count: usize,
    inertia: f64,
}

#[inline]
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn single_run(data: &Points, k: usize, seed: u64, progress: &mut Progress) -> Result<Run> {
    let mut rng = SplitMix64::new(seed);
    let (mut centroids, count) = seed_plus_plus(data, k, &mut rng)?;
    let mut labels = try_vec(data.n, 0u32, "k-means labels")?;
    let mut dist = try_vec(data.n, 0.0f64, "k-means distances")?;
    let mut bounds = Bounds::new(data.n, count)?;
    bounds.assign_all(data, &centroids, count, &mut labels);
    let mut sizes = try_vec(count, 0usize, "k-means cluster sizes")?;
    let mut previous = centroids.clone();
    for iteration in 0..MAX_ITERATIONS {
        progress.report(iteration as f32 / MAX_ITERATIONS as f32, "k-means")?;
        previous.copy_from_slice(&centroids);
        update_centroids(data, &labels, count, &mut centroids, &mut sizes);
        let changed = if sizes.contains(&0) {
            // Re-seeding moves points and centroids by hand: the bounds start over.
            reseed_empty_clusters(data, &mut centroids, &sizes, &mut labels, &mut dist);
            bounds.assign_all(data, &centroids, count, &mut labels)
        } else {
            bounds.assign_moved(data, &previous, &centroids, count, &mut labels)
        };
        if !changed {
            break;
        }
    }
    // The returned centroids are the means of the returned labels, whichever way the loop ended.
    update_centroids(data, &labels, count, &mut centroids, &mut sizes);
    let inertia = (0..data.n)
        .map(|i| {
            squared_distance(
                data.row(i),
                centroid(&centroids, data.dim, labels[i] as usize),
            )
        })
        .sum();
    progress.report(1.0, "k-means")?;
    Ok(Run {
        labels,
        centroids,
        count,
        inertia,
    })
}

/// Hamerly's bounds (Hamerly 2010, "Making k-means even faster"): per point an upper bound on
/// the distance to its centroid and a lower bound on that to every other; a point whose upper
/// bound is below both its lower bound and half the distance from its centroid to the nearest
/// other cannot change cluster, so its k distances are not computed. The bounds only skip
/// work: a point they do not prove settled is labelled by [`nearest_centroid`], exactly as
/// Lloyd's assignment labels it, and a skip needs a relative margin ([`SETTLED_MARGIN`]) far
/// above the rounding of the bounds, so the labels are Lloyd's bit for bit.
struct Bounds {
    upper: Vec<f64>,
    lower: Vec<f64>,
    /// Per centroid: half the distance to the nearest other centroid.
    half_gap: Vec<f64>,
    shift: Vec<f64>,
}

/// A point counts as settled when its upper bound is below its lower bounds by this relative
/// margin (the bounds' rounding is ~1e-16 per update, over at most `MAX_ITERATIONS` updates).
const SETTLED_MARGIN: f64 = 1e-9;

impl Bounds {
    fn new(n: usize, count: usize) -> Result<Self> {
        Ok(Bounds {
            upper: try_vec(n, 0.0f64, "k-means bounds")?,
            lower: try_vec(n, 0.0f64, "k-means bounds")?,
            half_gap: try_vec(count, 0.0f64, "k-means bounds")?,
            shift: try_vec(count, 0.0f64, "k-means bounds")?,
        })
    }

    /// Lloyd's assignment of every point, setting the bounds; whether any label changed.
    fn assign_all(
        &mut self,
        data: &Points,
        centroids: &[f64],
        count: usize,
        labels: &mut [u32],
    ) -> bool {
        let mut changed = false;
        for i in 0..data.n {
            changed |= self.reassign(data, centroids, count, i, labels);
        }
        changed
    }

    /// The assignment after the centroids moved from `previous` to `centroids`: the bounds
    /// are loosened by the moves, and only points they do not prove settled are measured.
    fn assign_moved(
        &mut self,
        data: &Points,
        previous: &[f64],
        centroids: &[f64],
        count: usize,
        labels: &mut [u32],
    ) -> bool {
        let dim = data.dim;
        let (mut largest, mut second, mut largest_at) = (0.0f64, 0.0f64, usize::MAX);
        for c in 0..count {
            let s =
                squared_distance(centroid(previous, dim, c), centroid(centroids, dim, c)).sqrt();
            self.shift[c] = s;
            if s > largest {
                (second, largest, largest_at) = (largest, s, c);
            } else if s > second {
                second = s;
            }
        }
        self.half_gaps(centroids, dim, count);
        let mut changed = false;
        for i in 0..data.n {
            let a = labels[i] as usize;
            self.upper[i] += self.shift[a];
            self.lower[i] -= if a == largest_at { second } else { largest };
            let bound = self.lower[i].max(self.half_gap[a]);
            if self.upper[i] < bound * (1.0 - SETTLED_MARGIN) {
                continue;
            }
            // Tighten the upper bound, then test again before measuring every centroid.
            self.upper[i] = squared_distance(data.row(i), centroid(centroids, dim, a)).sqrt();
            if self.upper[i] < bound * (1.0 - SETTLED_MARGIN) {
                continue;
            }
            changed |= self.reassign(data, centroids, count, i, labels);
        }
        changed
    }

    fn half_gaps(&mut self, centroids: &[f64], dim: usize, count: usize) {
        self.half_gap.fill(f64::INFINITY);
        for a in 0..count {
            for b in a + 1..count {
                let d = 0.5
                    * squared_distance(centroid(centroids, dim, a), centroid(centroids, dim, b))
                        .sqrt();
                self.half_gap[a] = self.half_gap[a].min(d);
                self.half_gap[b] = self.half_gap[b].min(d);
            }
        }
    }

    /// Point `i` labelled by [`nearest_centroid`], its bounds exact; whether its label changed.
    fn reassign(
        &mut self,
        data: &Points,
        centroids: &[f64],
        count: usize,
        i: usize,
        labels: &mut [u32],
    ) -> bool {
        let (best, best_d, second_d) = nearest_centroid(data.row(i), centroids, data.dim, count);
        self.upper[i] = best_d.sqrt();
        self.lower[i] = second_d.sqrt();
        let changed = labels[i] != best as u32;
        labels[i] = best as u32;
        changed
    }
}

/// The nearest centroid to `x` (the smallest index among equal squared distances, as Lloyd's
/// assignment takes it), its squared distance and the second smallest (+inf for one centroid).
fn nearest_centroid(x: &[f64], centroids: &[f64], dim: usize, count: usize) -> (usize, f64, f64) {
    let mut best = 0usize;
    let mut best_d = squared_distance(x, &centroids[..dim]);
    let mut second_d = f64::INFINITY;
    for c in 1..count {
        let d = squared_distance(x, centroid(centroids, dim, c));
        if d < best_d {
            second_d = best_d;
            best_d = d;
            best = c;
        } else if d < second_d {
            second_d = d;
        }
    }
    (best, best_d, second_d)
}

fn centroid(centroids: &[f64], dim: usize, c: usize) -> &[f64] {
    &centroids[c * dim..(c + 1) * dim]
}

/// k-means++ (Arthur & Vassilvitskii 2007): each next seed drawn with probability ∝ D², the
/// squared distance to the nearest seed so far. Stops early when every point coincides with a
/// seed (D² = 0 everywhere): then the seeds are all the distinct points, fewer than k.
fn seed_plus_plus(data: &Points, k: usize, rng: &mut SplitMix64) -> Result<(Vec<f64>, usize)> {
    let dim = data.dim;
    let mut centroids = try_vec(k * dim, 0.0f64, "k-means centroids")?;
    let first = ((rng.next_u64() as u128 * data.n as u128) >> 64) as usize;
    centroids[..dim].copy_from_slice(data.row(first));
    let mut nearest = try_vec(data.n, 0.0f64, "k-means++ distances")?;
    for (i, d) in nearest.iter_mut().enumerate() {
        *d = squared_distance(data.row(i), data.row(first));
    }
    let mut count = 1;
    while count < k {
        let total: f64 = nearest.iter().sum();
        if total <= 0.0 {
            break;
        }
        let chosen = draw_proportional(&nearest, total, rng);
        centroids[count * dim..(count + 1) * dim].copy_from_slice(data.row(chosen));
        for (i, d) in nearest.iter_mut().enumerate() {
            *d = d.min(squared_distance(data.row(i), data.row(chosen)));
        }
        count += 1;
    }
    centroids.truncate(count * dim);
    Ok((centroids, count))
}

/// An index drawn with probability weights[i] / total; never one of weight zero.
fn draw_proportional(weights: &[f64], total: f64, rng: &mut SplitMix64) -> usize {
    let target = rng.next_f64() * total;
    let mut acc = 0.0;
    let mut last_positive = 0;
    for (i, &w) in weights.iter().enumerate() {
        if w > 0.0 {
            acc += w;
            last_positive = i;
            if acc > target {
                return i;
            }
        }
    }
    // Rounding left the cumulative sum just short of the target.
    last_positive
}

/// Centroids become the means of their points, summed in point order; empty clusters keep
/// their previous centroid (and are reported through `sizes`).
fn update_centroids(
    data: &Points,
    labels: &[u32],
    count: usize,
    centroids: &mut [f64],
    sizes: &mut [usize],
) {
    let dim = data.dim;
    let mut sums = vec![0.0f64; count * dim];
    sizes.fill(0);
    for i in 0..data.n {
        let c = labels[i] as usize;
        sizes[c] += 1;
        for (s, x) in sums[c * dim..(c + 1) * dim].iter_mut().zip(data.row(i)) {
            *s += x;
        }
    }
    for c in 0..count {
        if sizes[c] > 0 {
            let inv = 1.0 / sizes[c] as f64;
            for (dst, s) in centroids[c * dim..(c + 1) * dim]
                .iter_mut()
                .zip(&sums[c * dim..(c + 1) * dim])
            {
                *dst = s * inv;
            }
        }
    }
}

/// An empty cluster takes the point farthest from its current centroid (the smallest index
/// among equals). If every point sits exactly on its centroid, there is nothing to split and the
/// cluster stays empty (it is dropped by the renumbering).
fn reseed_empty_clusters(
    data: &Points,
    centroids: &mut [f64],
    sizes: &[usize],
    labels: &mut [u32],
    dist: &mut [f64],
) {
    let dim = data.dim;
    for i in 0..data.n {
        dist[i] = squared_distance(data.row(i), centroid(centroids, dim, labels[i] as usize));
    }
    for (c, _) in sizes.iter().enumerate().filter(|(_, s)| **s == 0) {
        let mut far = None;
        let mut far_d = 0.0;
        for (i, &d) in dist.iter().enumerate() {
            if d > far_d {
                far_d = d;
                far = Some(i);
            }
        }
        let Some(i) = far else { return };
        centroids[c * dim..(c + 1) * dim].copy_from_slice(data.row(i));
        labels[i] = c as u32;
        dist[i] = 0.0;
    }
}

/// Renumbers clusters by their smallest point index and drops empty ones, so that the labels
/// are 0..count with no gaps and independent of which seed happened to be drawn first.
fn renumber_by_first_point(data: &Points, run: Run) -> Clustering {
    let dim = data.dim;
    let mut new_id = vec![u32::MAX; run.count];
    let mut order = Vec::with_capacity(run.count);
    for &l in &run.labels {
        let l = l as usize;
        if new_id[l] == u32::MAX {
            new_id[l] = order.len() as u32;
            order.push(l);
        }
    }
    let labels = run.labels.iter().map(|&l| new_id[l as usize]).collect();
    let mut centroids = Vec::with_capacity(order.len() * dim);
    for &old in &order {
        centroids.extend_from_slice(centroid(&run.centroids, dim, old));
    }
    Clustering {
        labels,
        centroids,
        inertia: run.inertia,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;

    /// Points around `centres` (each dim long), `per` each, interleaved so that blob b owns the
    /// indices ≡ b mod #blobs; returns the points and the true blob of each.
    fn blobs(centres: &[Vec<f64>], per: usize, spread: f64, seed: u64) -> (Vec<f64>, Vec<u32>) {
        let mut rng = SplitMix64::new(seed);
        let mut pts = vec![];
        let mut truth = vec![];
        for _ in 0..per {
            for (b, c) in centres.iter().enumerate() {
                for &x in c {
                    // Sum of uniforms: a bounded, roughly Gaussian perturbation.
                    let g: f64 = (0..4).map(|_| rng.next_f64() - 0.5).sum();
                    pts.push(x + spread * g);
                }
                truth.push(b as u32);
            }
        }
        (pts, truth)
    }

    /// Lloyd's plain iterations, every distance measured each time: the reference that
    /// Hamerly's bounds must reproduce bit for bit.
    fn assign_to_nearest(
        data: &Points,
        centroids: &[f64],
        count: usize,
        labels: &mut [u32],
        dist: &mut [f64],
    ) -> bool {
        let dim = data.dim;
        let mut changed = false;
        for i in 0..data.n {
            let x = data.row(i);
            let mut best = 0usize;
            let mut best_d = squared_distance(x, &centroids[..dim]);
            for c in 1..count {
                let d = squared_distance(x, centroid(centroids, dim, c));
                if d < best_d {
                    best_d = d;
                    best = c;
                }
            }
            if labels[i] != best as u32 {
                labels[i] = best as u32;
                changed = true;
            }
            dist[i] = best_d;
        }
        changed
    }

    fn lloyd_run(data: &Points, k: usize, seed: u64) -> Run {
        let mut rng = SplitMix64::new(seed);
        let (mut centroids, count) = seed_plus_plus(data, k, &mut rng).unwrap();
        let mut labels = vec![0u32; data.n];
        let mut dist = vec![0.0f64; data.n];
        assign_to_nearest(data, &centroids, count, &mut labels, &mut dist);
        let mut sizes = vec![0usize; count];
        for _ in 0..MAX_ITERATIONS {
            update_centroids(data, &labels, count, &mut centroids, &mut sizes);
            if sizes.contains(&0) {
                reseed_empty_clusters(data, &mut centroids, &sizes, &mut labels, &mut dist);
            }
            if !assign_to_nearest(data, &centroids, count, &mut labels, &mut dist) {
                break;
            }
        }
        update_centroids(data, &labels, count, &mut centroids, &mut sizes);
        let inertia = (0..data.n)
            .map(|i| {
                squared_distance(
                    data.row(i),
                    centroid(&centroids, data.dim, labels[i] as usize),
                )
            })
            .sum();
        Run {
            labels,
            centroids,
            count,
            inertia,
        }
    }

    #[test]
    fn bounds_give_lloyds_runs_bit_for_bit() {
        // Overlapping blobs (many points near cluster borders), a lattice (exact ties between
        // centroids), duplicates, and more clusters than blobs, as the over-segmentation asks.
        let (overlapping, _) = blobs(&five_centres(), 400, 8.0, 3);
        let lattice: Vec<f64> = (0..900)
            .flat_map(|i| [(i % 30) as f64, (i / 30) as f64])
            .collect();
        let duplicates: Vec<f64> = (0..600)
            .flat_map(|i| [(i % 7) as f64, 0.5 * (i % 3) as f64, 1.0])
            .collect();
        for (points, dim) in [(&overlapping, 3), (&lattice, 2), (&duplicates, 3)] {
            let data = Points {
                x: points,
                n: points.len() / dim,
                dim,
            };
            for k in [1, 2, 5, 15, 40] {
                for restart in 0..6 {
                    let seed = run_seed(11, restart);
                    let fast = single_run(&data, k, seed, &mut Progress::none()).unwrap();
                    let reference = lloyd_run(&data, k, seed);
                    assert_eq!(
                        fast.labels, reference.labels,
                        "dim {dim}, k {k}, restart {restart}"
                    );
                    assert_eq!(fast.count, reference.count);
                    assert_eq!(
                        fast.centroids
                            .iter()
                            .map(|x| x.to_bits())
                            .collect::<Vec<_>>(),
                        reference
                            .centroids
                            .iter()
                            .map(|x| x.to_bits())
                            .collect::<Vec<_>>()
                    );
                    assert_eq!(fast.inertia.to_bits(), reference.inertia.to_bits());
                }
            }
        }
    }

    fn same_partition(a: &[u32], b: &[u32]) -> bool {
        let mut map = std::collections::HashMap::new();
        let mut back = std::collections::HashMap::new();
        a.iter()
            .zip(b)
            .all(|(x, y)| *map.entry(*x).or_insert(*y) == *y && *back.entry(*y).or_insert(*x) == *x)
    }

    fn five_centres() -> Vec<Vec<f64>> {
        vec![
            vec![0.0, 0.0, 0.0],
            vec![10.0, 0.0, 0.0],
            vec![0.0, 10.0, 0.0],
            vec![0.0, 0.0, 10.0],
            vec![10.0, 10.0, 10.0],
        ]
    }

    #[test]
    fn recovers_well_separated_blobs() {
        let (pts, truth) = blobs(&five_centres(), 200, 1.0, 7);
        let c = kmeans(&pts, truth.len(), 3, 5, 10, 42, &mut Progress::none()).unwrap();
        assert!(same_partition(&c.labels, &truth));
        assert_eq!(c.centroids.len(), 5 * 3);
        assert!(c.inertia.is_finite() && c.inertia > 0.0);
    }

    #[test]
    fn deterministic_and_seed_independent_labels() {
        let (pts, truth) = blobs(&five_centres(), 100, 1.0, 3);
        let a = kmeans(&pts, truth.len(), 3, 5, 4, 1, &mut Progress::none()).unwrap();
        let b = kmeans(&pts, truth.len(), 3, 5, 4, 1, &mut Progress::none()).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.inertia.to_bits(), b.inertia.to_bits());
        // Another seed finds the same blobs and, thanks to the renumbering, the same ids.
        let c = kmeans(&pts, truth.len(), 3, 5, 4, 99, &mut Progress::none()).unwrap();
        assert_eq!(a.labels, c.labels);
    }

    #[test]
    fn labels_increase_with_smallest_point_index() {
        let (pts, truth) = blobs(&five_centres(), 50, 1.0, 11);
        let c = kmeans(&pts, truth.len(), 3, 5, 3, 5, &mut Progress::none()).unwrap();
        // Blobs are interleaved, so point b is the first of blob b: its label must be b.
        assert_eq!(&c.labels[..5], &[0, 1, 2, 3, 4]);
        let mut next = 0;
        for &l in &c.labels {
            assert!(l <= next);
            if l == next {
                next += 1;
            }
        }
        assert_eq!(next, 5);
    }

    #[test]
    fn k_larger_than_distinct_points_gives_fewer_clusters() {
        // 12 points, only 3 distinct positions.
        let pos = [[0.0, 0.0], [1.0, 0.0], [0.0, 5.0]];
        let pts: Vec<f64> = (0..12).flat_map(|i| pos[(i * 7) % 3]).collect();
        let c = kmeans(&pts, 12, 2, 8, 5, 0, &mut Progress::none()).unwrap();
        assert_eq!(c.centroids.len(), 3 * 2);
        assert_eq!(c.inertia, 0.0);
        assert_eq!(c.labels.iter().max(), Some(&2));
        for i in 0..12 {
            let l = c.labels[i] as usize;
            assert_eq!(&c.centroids[2 * l..2 * l + 2], &pts[2 * i..2 * i + 2]);
        }
        // All equal points: one cluster.
        let same = vec![3.5; 20];
        let c = kmeans(&same, 10, 2, 4, 2, 0, &mut Progress::none()).unwrap();
        assert_eq!(c.labels, vec![0; 10]);
        assert_eq!(c.centroids, vec![3.5, 3.5]);
    }

    #[test]
    fn degenerate_sizes() {
        let c = kmeans(&[1.0, 2.0], 1, 2, 3, 2, 0, &mut Progress::none()).unwrap();
        assert_eq!(c.labels, vec![0]);
        assert_eq!(c.centroids, vec![1.0, 2.0]);
        assert_eq!(c.inertia, 0.0);
        let c = kmeans(&[], 0, 3, 3, 2, 0, &mut Progress::none()).unwrap();
        assert!(c.labels.is_empty());
        let c = kmeans(&[], 4, 0, 3, 2, 0, &mut Progress::none()).unwrap();
        assert_eq!(c.labels, vec![0; 4]);
        assert!(kmeans(&[1.0], 1, 1, 0, 1, 0, &mut Progress::none()).is_err());
        assert!(kmeans(&[f64::NAN], 1, 1, 1, 1, 0, &mut Progress::none()).is_err());
        assert!(kmeans(&[1.0, 2.0], 1, 1, 1, 1, 0, &mut Progress::none()).is_err());
    }

    #[test]
    fn cancel_returns_cancelled() {
        let (pts, truth) = blobs(&five_centres(), 20, 1.0, 1);
        let mut cb = |_: f32, _: &str| false;
        let err = kmeans(&pts, truth.len(), 3, 5, 2, 0, &mut Progress::new(&mut cb)).unwrap_err();
        assert_eq!(err.kind, ErrorKind::Cancelled);
    }

    #[test]
    fn recovers_ten_blobs_among_100k_points() {
        let centres: Vec<Vec<f64>> = (0..10)
            .map(|b| (0..10).map(|d| if d == b { 5.0 } else { 0.0 }).collect())
            .collect();
        let (pts, truth) = blobs(&centres, 10_000, 1.0, 5);
        let c = kmeans(&pts, truth.len(), 10, 10, 10, 1, &mut Progress::none()).unwrap();
        assert!(same_partition(&c.labels, &truth));
    }

    /// Restarts on several threads give the sequential result bit for bit, on overlapping
    /// blobs where restarts end in different local minima (so which one wins matters).
    #[test]
    fn thread_count_does_not_change_the_result() {
        let (pts, truth) = blobs(&five_centres(), 60, 4.0, 13);
        let run = |threads| {
            let mut p = Progress::none();
            kmeans_on_threads(&pts, truth.len(), 3, 7, 23, 9, threads, &mut p).unwrap()
        };
        let one = run(1);
        let inertias: Vec<u64> = (0..23)
            .map(|r| {
                let data = Points {
                    x: &pts,
                    n: truth.len(),
                    dim: 3,
                };
                let run = single_run(&data, 7, run_seed(9, r), &mut Progress::none()).unwrap();
                run.inertia.to_bits()
            })
            .collect();
        let mut distinct = inertias.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert!(distinct.len() > 1, "every restart found the same minimum");
        for threads in [2, 3, 8, 64] {
            let many = run(threads);
            assert_eq!(many, one, "{threads} threads");
            assert_eq!(many.inertia.to_bits(), one.inertia.to_bits());
        }
    }

    #[test]
    fn cancel_on_threads_returns_cancelled() {
        let (pts, truth) = blobs(&five_centres(), 20, 1.0, 1);
        let mut cb = |_: f32, _: &str| false;
        let mut p = Progress::new(&mut cb);
        let err = kmeans_on_threads(&pts, truth.len(), 3, 5, 8, 0, 2, &mut p).unwrap_err();
        assert_eq!(err.kind, ErrorKind::Cancelled);
    }
}
