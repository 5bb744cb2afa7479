//! Benchmark (not a test) of the GCF method:
//!  1. exact mode's flow time per vertex (source) per iteration on ~2.5k, ~5k and ~10k-vertex
//!     meshes (spot, elephant, camelhead and horse10k), all cores, beside the paper's Table 1 (MATLAB,
//!     i7-4770): N of exact mode's source groups (default 24, each up to 8 neighbouring
//!     sources, `grouped_curvature_flow`) spread over the mesh, as exact mode runs them;
//!  2. the exact full metric at 10k: projected from (1) (run it with --exact-10k);
//!  3. landmark against exact labels where both run (decimated knight, beads; at 10k against
//!     the stored exact labels of camelhead, horse10k and armadillo10k at k = 6 and at the
//!     default k = 4, camelhead also with 128 and 256 landmarks), and the landmark
//!     segmentation end to end at 10k and ~100k (cheburashka subdivided twice), with the peak
//!     memory of the process: with the default proxy (flows on a ~4000-vertex remesh) and, at
//!     10k (or with --full-100k also at 100k, ~10 min), with the flows on the mesh itself, and
//!     the agreement of the two.
//!
//!   cargo run --release --example bench_gcf [-- --groups N] [--exact-10k] [--skip-100k]
//!                                           [--full-100k]
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::metric::{DEFAULT_LANDMARKS, MetricMode, compute_gcf_metric, exact_flow_sample};
use gcfseg::gcf::segmentation::{GcfParams, gcf_segment};
use gcfseg::{Mesh, Progress};
use std::path::PathBuf;
use std::time::Instant;

fn shared(name: &str) -> PathBuf {
    let p = support::project_root().join("../shared/meshes").join(name);
    if p.exists() {
        p
    } else {
        support::project_root().join("tests/data").join(name)
    }
}

fn peak_rss_mb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn segment(mesh: &Mesh, p: &GcfParams) -> (Vec<u32>, f64, f64) {
    let t = Instant::now();
    let m = compute_gcf_metric(mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    let tm = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let s = gcf_segment(mesh, &m, p, usize::MAX, &mut Progress::none()).unwrap();
    (s.vertex_labels, tm, t.elapsed().as_secs_f64())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let groups: usize = args
        .iter()
        .position(|a| a == "--groups")
        .map_or(24, |i| args[i + 1].parse().unwrap());
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("GCF benchmark, {threads} threads, 100 flow iterations, heat initial metric");
    println!(
        "\n1. exact mode's flow time per vertex (source) per iteration: {groups} of its source groups\n   (up to 8 neighbouring sources each) spread over the mesh, median of 3"
    );
    println!(
        "   {:<14} {:>7} {:>12} {:>16} {:>8}",
        "mesh", "n", "gcfseg ms", "paper ms (MATLAB)", "ratio"
    );
    let mut per_10k = f64::NAN;
    let mut n_10k = 0;
    let mut bar = vec![];
    for (file, paper, paper_label) in [
        ("spot.obj", 3.123, "3.123 (2.5k)"),
        ("elephant.obj", 12.35, "12.35 (5k)"),
        ("camelhead.off", 27.52, "27.52 (10k)"),
        ("horse10k.off", 27.52, "27.52 (10k)"),
    ] {
        let raw = if file == "horse10k.off" {
            support::data_mesh(file)
        } else {
            support::read_mesh(&shared(file))
        };
        let mesh = raw.to_mesh();
        let p = GcfParams::default();
        let mut times = vec![];
        for _ in 0..3 {
            let t = Instant::now();
            let (_, steps) = exact_flow_sample(&mesh, &p.metric, groups).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3 / steps as f64);
        }
        times.sort_by(f64::total_cmp);
        let ms = times[1];
        println!(
            "   {:<14} {:>7} {:>12.3} {:>16} {:>7.1}×",
            file,
            raw.positions.len(),
            ms,
            paper_label,
            paper / ms
        );
        if file == "camelhead.off" {
            per_10k = ms;
            n_10k = raw.positions.len();
        }
        if paper_label.ends_with("(10k)") {
            bar.push(format!(
                "{file} {}",
                if ms <= 1.0 { "PASS" } else { "FAIL" }
            ));
        }
    }
    // A sample's groups are not the whole metric's: it has run 9–25 % below the whole on
    // camelhead (0.80 against 0.87), so it only estimates the bar; --exact-10k
    // measures it.
    println!(
        "   bar: at most 1 ms per vertex per iteration at 10k on 2 cores, on this sample: {}\n   (an estimate: on camelhead the sample has run 9-25 % below the whole metric; --exact-10k measures that)",
        bar.join(", ")
    );

    println!("\n2. exact full metric at 10k (camelhead, n = {n_10k})");
    let projected = per_10k * 1e-3 * 100.0 * n_10k as f64;
    println!(
        "   projected from (1): {projected:.0} s ({:.1} min); R needs {} MB",
        projected / 60.0,
        (8 * n_10k * n_10k) >> 20
    );
    if args.iter().any(|a| a == "--exact-10k") {
        let raw = support::read_mesh(&shared("camelhead.off"));
        let mut p = GcfParams {
            k: 6,
            refine_boundaries: false, // the clustering's labels, as stored exact ones are
            ..GcfParams::default()
        };
        p.metric.mode = MetricMode::Exact;
        let (exact, tm, ts) = segment(&raw.to_mesh(), &p);
        let ms = tm * 1e3 / (100.0 * n_10k as f64);
        println!(
            "   measured: metric {tm:.0} s = {ms:.3} ms per vertex per iteration (bar {}), segmentation {ts:.2} s",
            if ms <= 1.0 { "PASS" } else { "FAIL" }
        );
        p.metric.mode = MetricMode::Landmark;
        let (landmark, tm, ts) = segment(&raw.to_mesh(), &p);
        println!(
            "   landmark: {:.1} s; agreement with exact {:.4}",
            tm + ts,
            matched_agreement(&exact, &landmark)
        );
    }

    println!(
        "\n3. landmark against exact labels, and landmark end to end ({DEFAULT_LANDMARKS} landmarks unless said)"
    );
    for (name, raw, k) in [
        (
            "decimated-knight",
            support::data_mesh("decimated-knight.off"),
            6,
        ),
        (
            "beads (3)",
            support::beads(&[1.0, 0.8, 1.0], 0.6, 0.2, 0.15, 0),
            3,
        ),
    ] {
        let mesh = raw.to_mesh();
        let mut p = GcfParams {
            k,
            refine_boundaries: false, // the clustering's labels, as stored exact ones are
            ..GcfParams::default()
        };
        p.metric.mode = MetricMode::Exact;
        let (exact, te, se) = segment(&mesh, &p);
        p.metric.mode = MetricMode::Landmark;
        let (landmark, tl, sl) = segment(&mesh, &p);
        println!(
            "   {name:<18} n {:>6} k {k}: exact {:.1} s, landmark {:.2} s, agreement {:.4}",
            raw.positions.len(),
            te + se,
            tl + sl,
            matched_agreement(&exact, &landmark)
        );
    }
    // The 10k meshes, with the prefix of their stored exact labels (tests/data/PREFIX_kK.labels).
    let mut big = vec![
        (
            "camelhead 10k",
            support::read_mesh(&shared("camelhead.off")),
            Some("camelhead_exact"),
        ),
        (
            "horse10k",
            support::data_mesh("horse10k.off"),
            Some("horse10k_exact"),
        ),
        (
            "armadillo10k",
            support::data_mesh("armadillo10k.off"),
            Some("armadillo10k_exact"),
        ),
    ];
    if !args.iter().any(|a| a == "--skip-100k") {
        let raw = support::read_mesh(&shared("cheburashka.off"));
        big.push((
            "cheburashka ×16",
            support::subdivide(&support::subdivide(&raw)),
            None,
        ));
    }
    let full_100k = args.iter().any(|a| a == "--full-100k");
    for (name, raw, stored) in big {
        let mesh = raw.to_mesh();
        let mut p = GcfParams {
            k: 6,
            refine_boundaries: false, // the clustering's labels, as stored exact ones are
            ..GcfParams::default()
        };
        p.metric.mode = MetricMode::Landmark;
        let t = Instant::now();
        let (proxy, tm, ts) = segment(&mesh, &p);
        println!(
            "   {name:<18} n {:>6}: landmark end to end {:.1} s (metric {tm:.1} s, embedding + k-means {ts:.2} s), peak RSS so far {:.0} MB",
            raw.positions.len(),
            t.elapsed().as_secs_f64(),
            peak_rss_mb()
        );
        let exact = stored.and_then(|prefix| {
            let more = name.starts_with("camelhead");
            landmarks_against_exact_10k(&mesh, name, prefix, &proxy, more)
        });
        if stored.is_some() || full_100k {
            p.metric.flow_vertices = usize::MAX;
            let t = Instant::now();
            let (full, tm, ts) = segment(&mesh, &p);
            println!(
                "   {name:<18} flows on the mesh itself: {:.1} s (metric {tm:.1} s, embedding + k-means {ts:.2} s); labels agree with the proxy's on {:.4}",
                t.elapsed().as_secs_f64(),
                matched_agreement(&full, &proxy)
            );
            if let Some(exact) = &exact {
                println!(
                    "   {name:<18} flows on the mesh itself against exact labels: agreement {:.4}",
                    matched_agreement(exact, &full)
                );
            }
        }
    }
}

fn stored_labels(file: &str) -> Option<Vec<u32>> {
    let path = support::project_root().join("tests/data").join(file);
    match std::fs::read_to_string(&path) {
        Ok(text) => Some(text.lines().map(|l| l.parse().unwrap()).collect()),
        Err(_) => {
            println!("   (no {}: no agreement at 10k)", path.display());
            None
        }
    }
}

/// Landmark labels of a 10k mesh at k = 6 (`default_labels`) and at the default k (4) against
/// its exact ones, stored in `tests/data/PREFIX_k6.labels` and `PREFIX_k4.labels` (exact mode
/// takes 17–33 min there: written by `bench/exact_reference.rs` and
/// `bench/exact_compare.rs`; stale when the metric's or the segmentation's defaults
/// change); with `more`, also at 128 and 256 landmarks (k = 6). Returns the k = 6 labels.
fn landmarks_against_exact_10k(
    mesh: &Mesh,
    name: &str,
    prefix: &str,
    default_labels: &[u32],
    more: bool,
) -> Option<Vec<u32>> {
    let exact = stored_labels(&format!("{prefix}_k6.labels"))?;
    println!(
        "   {name:<18} k 6, landmarks {DEFAULT_LANDMARKS} (default) against exact labels: agreement {:.4}",
        matched_agreement(&exact, default_labels)
    );
    let default_k = GcfParams::default().k;
    if let Some(exact_k) = stored_labels(&format!("{prefix}_k{default_k}.labels")) {
        let (labels, seconds) = timed_landmark_labels(mesh, default_k, DEFAULT_LANDMARKS);
        println!(
            "   {name:<18} k {default_k} (default): end to end {seconds:.1} s, agreement with exact {:.4}",
            matched_agreement(&exact_k, &labels)
        );
    }
    for m in [64, 128, 256]
        .into_iter()
        .filter(|&m| more && m != DEFAULT_LANDMARKS)
    {
        let (labels, seconds) = timed_landmark_labels(mesh, 6, m);
        println!(
            "   {name:<18} k 6, landmarks {m}: end to end {seconds:.1} s, agreement with exact {:.4}",
            matched_agreement(&exact, &labels)
        );
    }
    Some(exact)
}

/// Landmark labels of `mesh` at k with m landmarks (defaults otherwise), and the seconds they
/// took end to end.
fn timed_landmark_labels(mesh: &Mesh, k: usize, m: usize) -> (Vec<u32>, f64) {
    let mut p = GcfParams {
        k,
        refine_boundaries: false, // the clustering's labels, as stored exact ones are
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Landmark;
    p.metric.landmarks = m;
    let t = Instant::now();
    let (labels, _, _) = segment(mesh, &p);
    (labels, t.elapsed().as_secs_f64())
}
