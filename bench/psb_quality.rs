//! The quality benchmark over the Princeton Segmentation Benchmark's development set:
//! segments each mesh with each method and setting and scores it against every human
//! segmentation of that mesh with `gcfseg::eval::quality::compare`: Rand Index error, GCE, LCE,
//! cut discrepancy and Hamming distance (each averaged over the mesh's humans), the segment
//! count chosen against the humans' counts, and the seconds taken. Means per category and
//! overall go to stdout as markdown and, with `--out DIR`, to DIR/psb_quality.md and
//! DIR/psb_quality.json (aggregates only; `--per-mesh` adds per-mesh rows to the JSON, for
//! local use only: the data set is for academic use, and nothing derived per mesh from it is
//! committed).
//!
//!     cargo run --release --example psb_quality -- [DIR] [--sample N] [--skip M]
//!         [--methods gcf,fiedler]
//!         [--k auto,human,2-12,m12@0.3] [--out DIR] [--per-mesh]
//!         [--gcf landmarks=64,flow_vertices=4000,iterations=100,time_step=0.01] [--raw-boundaries]
//!
//! DIR (default ~/.cache/gcfseg/psb-dev) holds off/ID.off, seg/ID/ID_N.seg (one face label per
//! line, one file per human), ids.txt and categories.tsv (id, category). `--sample N` takes the
//! first N ids of each category (in ids.txt's order; deterministic), after the first M with
//! `--skip M` (a sample disjoint from the one a change was developed on). `--methods` may be
//! `none` (only the humans row).
//!
//! Settings: each method with k = 0 (automatic, "auto") and with k = the most common count of
//! the mesh's humans ("human", ties to the smaller), or as `--k` lists them: a fixed k on
//! every mesh (`5`, or a range `2-12`: the k curve a rule for k is judged against) or a k whose
//! segments are then merged across boundaries of mean concavity below a bound in radians
//! (`m12@0.3`: `segmentation::concave_merge`; `s12@0.06` on smoothed normals, `c12@3` in
//! multiples of the mesh's mean crease, a suffix `p0.05` adds a least protrusion, `q0.07` a
//! slice protrusion (neighbours both below it merge first), and `h15@…` instead of `s15@…`
//! merges on down to the humans' most common k (weakest boundary first); Fiedler's
//! bands merge with their neighbours in Fiedler order only); plus the
//! "humans" row, each human scored against the mesh's other humans (leave-one-out), the check against the benchmark's
//! published human-vs-human Rand Index error (0.103 over its 380 meshes): over the 323 meshes
//! of the development set it gives 0.1036 by face count (`compare`'s RI, the benchmark's) and
//! 0.1088 with each face weighted by its area ("RI err (area)", given for every row as the
//! comparison). "k ±2" is the fraction of meshes whose count is within 2
//! of the median of the humans' counts (for the humans row, each human against the median of
//! the others). A GCF run's seconds include its metric, computed once per mesh and shared by
//! the auto and human runs. A failure on one mesh (an error or a panic) is recorded and the
//! run goes on. Cut discrepancy is +∞ when a side has no cut (one segment): the means are over
//! the finite values, and the count of infinite ones is given beside them.
#[path = "../tests/support/mod.rs"]
mod support;

use gcfseg::eval::quality::{Quality, compare};
use gcfseg::segmentation::concave_merge::{MergeParams, Strength, merge_weak_boundaries};
use gcfseg::{FiedlerParams, GcfParams, Mesh, Progress, Session};
use glam::DVec3;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Copy, PartialEq)]
enum Method {
    Gcf,
    Fiedler,
}

#[derive(Clone, Copy, PartialEq)]
enum KSetting {
    Auto,
    Human,
    /// The same k on every mesh (`--k 2-12` gives the k curve a rule for k is judged on).
    Fixed(usize),
    /// k = `from`, then segments merged across boundaries weaker than `mrad` thousandths of
    /// the strength (`segmentation::concave_merge`): mean vertex concavity in radians
    /// (`--k m12@0.3`) or, `relative`, the mean crease over the mesh's mean (`--k c12@3`).
    Merged {
        from: usize,
        mrad: u32,
        relative: bool,
        smoothed: bool,
        /// Thousandths of the least protrusion (`MergeParams::min_protrusion`; `s12@0.06p0.05`).
        protrusion: u32,
        /// Thousandths of the slice protrusion (`MergeParams::slice_protrusion`;
        /// `s15@0.06p0.04q0.07`).
        slices: u32,
        /// Merged down to the humans' most common k (`h15@0.06p0.04q0.07`): the rule's merges
        /// stop there, and the weakest boundaries go on merging until it is reached.
        to_human: bool,
    },
}

impl KSetting {
    fn name(self) -> String {
        match self {
            KSetting::Auto => "auto k".into(),
            KSetting::Human => "human k".into(),
            KSetting::Fixed(k) => format!("k = {k}"),
            KSetting::Merged {
                from,
                mrad,
                relative,
                smoothed,
                protrusion,
                slices,
                to_human,
            } => {
                let unit = if relative {
                    "× mean crease"
                } else if smoothed {
                    "rad (smoothed normals)"
                } else {
                    "rad"
                };
                let p = if protrusion > 0 {
                    format!(", protrusion {:.3}", protrusion as f64 / 1000.0)
                } else {
                    String::new()
                };
                let q = if slices > 0 {
                    format!(", slices {:.3}", slices as f64 / 1000.0)
                } else {
                    String::new()
                };
                let h = if to_human {
                    ", down to the humans' k"
                } else {
                    ""
                };
                format!(
                    "k = {from} merged below {:.2} {unit}{p}{q}{h}",
                    mrad as f64 / 1000.0
                )
            }
        }
    }
}

/// `auto`, `human`, a k, or a range of k (`2-12`).
fn parse_k_settings(list: &str) -> Vec<KSetting> {
    let k = |s: &str| -> usize {
        s.parse()
            .ok()
            .filter(|&k| k > 0)
            .unwrap_or_else(|| usage(&format!("unknown k setting {s}")))
    };
    list.split(',')
        .flat_map(|s| match s {
            "auto" => vec![KSetting::Auto],
            "human" => vec![KSetting::Human],
            _ if s.starts_with(['m', 'c', 's', 'h']) => {
                let (from, rad) = s[1..]
                    .split_once('@')
                    .unwrap_or_else(|| usage(&format!("{s}: mK@RADIANS")));
                let (rad, slices) = rad.split_once('q').unwrap_or((rad, "0"));
                let (rad, protrusion) = rad.split_once('p').unwrap_or((rad, "0"));
                let num = |x: &str| -> f64 {
                    x.parse()
                        .unwrap_or_else(|_| usage(&format!("{s}: mK@RADIANS[pPROTRUSION]")))
                };
                let (rad, protrusion, slices) = (num(rad), num(protrusion), num(slices));
                vec![KSetting::Merged {
                    from: k(from),
                    mrad: (rad * 1000.0).round() as u32,
                    relative: s.starts_with('c'),
                    smoothed: s.starts_with(['s', 'h']),
                    protrusion: (protrusion * 1000.0).round() as u32,
                    slices: (slices * 1000.0).round() as u32,
                    to_human: s.starts_with('h'),
                }]
            }
            _ => match s.split_once('-') {
                Some((a, b)) => (k(a)..=k(b)).map(KSetting::Fixed).collect(),
                None => vec![KSetting::Fixed(k(s))],
            },
        })
        .collect()
}

struct Args {
    dir: PathBuf,
    sample: Option<usize>,
    skip: usize,
    methods: Vec<Method>,
    ks: Vec<KSetting>,
    out: Option<PathBuf>,
    per_mesh: bool,
    /// The GCF parameters every GCF run starts from (`--gcf landmarks=32,iterations=50`).
    gcf: GcfParams,
    /// The methods' cuts as drawn, not moved onto concave creases (`--raw-boundaries`).
    raw_boundaries: bool,
}

fn usage(msg: &str) -> ! {
    eprintln!(
        "{msg}\nusage: psb_quality [DIR] [--sample N] [--skip M] [--methods gcf,fiedler|none] [--k auto,human,2-12] [--out DIR] [--per-mesh] [--gcf key=value,…] [--raw-boundaries]"
    );
    std::process::exit(2)
}

fn parse_args() -> Args {
    let home = std::env::var("HOME").unwrap_or_else(|_| "/root".into());
    let mut a = Args {
        dir: PathBuf::from(home).join(".cache/gcfseg/psb-dev"),
        sample: None,
        skip: 0,
        methods: vec![Method::Gcf, Method::Fiedler],
        ks: vec![KSetting::Auto, KSetting::Human],
        out: None,
        per_mesh: false,
        gcf: GcfParams::default(),
        raw_boundaries: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = || {
            it.next()
                .unwrap_or_else(|| usage(&format!("{arg} needs a value")))
        };
        match arg.as_str() {
            "--skip" => {
                a.skip = value()
                    .parse()
                    .unwrap_or_else(|_| usage("--skip takes a count"))
            }
            "--sample" => {
                a.sample = Some(
                    value()
                        .parse()
                        .unwrap_or_else(|_| usage("--sample takes a count")),
                )
            }
            "--methods" => {
                let v = value();
                a.methods = v
                    .split(',')
                    .filter(|s| !s.is_empty() && *s != "none")
                    .map(|s| match s {
                        "gcf" => Method::Gcf,
                        "fiedler" => Method::Fiedler,
                        _ => usage(&format!("unknown method {s}")),
                    })
                    .collect();
            }
            "--k" => {
                a.ks = parse_k_settings(&value());
            }
            "--out" => a.out = Some(PathBuf::from(value())),
            "--per-mesh" => a.per_mesh = true,
            "--raw-boundaries" => a.raw_boundaries = true,
            "--gcf" => parse_gcf_params(&value(), &mut a.gcf),
            "-h" | "--help" => usage(""),
            s if s.starts_with("--") => usage(&format!("unknown option {s}")),
            s => a.dir = PathBuf::from(s),
        }
    }
    a
}

/// `key=value,…` over GCF's defaults: landmarks, flow_vertices, iterations, time_step,
/// tolerance, restarts, sigma (the CLI's options of the same names).
fn parse_gcf_params(list: &str, p: &mut GcfParams) {
    for kv in list.split(',').filter(|s| !s.is_empty()) {
        let (key, v) = kv
            .split_once('=')
            .unwrap_or_else(|| usage(&format!("--gcf {kv}: key=value")));
        let bad = format!("--gcf {kv}: not a number");
        let int = || v.parse::<usize>().unwrap_or_else(|_| usage(&bad));
        let real = || v.parse::<f64>().unwrap_or_else(|_| usage(&bad));
        match key {
            "landmarks" => p.metric.landmarks = int(),
            "flow_vertices" => p.metric.flow_vertices = int(),
            "iterations" => p.metric.flow.iterations = int() as u32,
            "time_step" => p.metric.flow.time_step = real(),
            "tolerance" => p.metric.flow.tolerance = real(),
            "restarts" => p.restarts = int(),
            "sigma" => p.sigma = real(),
            _ => usage(&format!("--gcf: unknown parameter {key}")),
        }
    }
}

/// One mesh of the data set with its human segmentations.
struct Item {
    id: String,
    category: String,
    mesh: Mesh,
    humans: Vec<Vec<u32>>,
}

impl Item {
    fn human_counts(&self) -> Vec<usize> {
        self.humans.iter().map(|h| distinct(h)).collect()
    }
}

fn distinct(labels: &[u32]) -> usize {
    let mut v = labels.to_vec();
    v.sort_unstable();
    v.dedup();
    v.len()
}

/// The most common count, ties to the smaller.
fn mode(counts: &[usize]) -> usize {
    let mut freq: BTreeMap<usize, usize> = BTreeMap::new();
    for &c in counts {
        *freq.entry(c).or_default() += 1;
    }
    let best = freq.values().copied().max().unwrap_or(0);
    freq.into_iter()
        .find(|&(_, f)| f == best)
        .map_or(0, |(c, _)| c)
}

fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

fn load(dir: &Path, id: &str, category: &str) -> Result<Item, String> {
    let off = dir.join("off").join(format!("{id}.off"));
    let raw = catch_unwind(|| support::read_mesh(&off))
        .map_err(|p| format!("{}: {}", off.display(), panic_text(&p)))?;
    let mesh = Mesh::new(
        raw.positions
            .iter()
            .map(|p| DVec3::from_array(*p))
            .collect(),
        raw.triangles.clone(),
    )
    .map_err(|e| format!("{}: {e}", off.display()))?;
    let seg_dir = dir.join("seg").join(id);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&seg_dir)
        .map_err(|e| format!("{}: {e}", seg_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "seg"))
        .collect();
    files.sort();
    let mut humans = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
        let labels: Vec<u32> = text
            .split_whitespace()
            .map(|t| t.parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}: {e}", f.display()))?;
        if labels.len() != mesh.triangles.len() {
            return Err(format!(
                "{}: {} labels for {} faces",
                f.display(),
                labels.len(),
                mesh.triangles.len()
            ));
        }
        humans.push(labels);
    }
    if humans.is_empty() {
        return Err(format!("{}: no .seg files", seg_dir.display()));
    }
    Ok(Item {
        id: id.into(),
        category: category.into(),
        mesh,
        humans,
    })
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "panic".into())
}

/// 1 − RI with each face weighted by its area (pairs of surface points instead of face pairs).
fn area_rand_index_error(mesh: &Mesh, a: &[u32], b: &[u32]) -> f64 {
    let mut cells: BTreeMap<(u32, u32), f64> = BTreeMap::new();
    let mut ma: BTreeMap<u32, f64> = BTreeMap::new();
    let mut mb: BTreeMap<u32, f64> = BTreeMap::new();
    let mut total = 0.0;
    for (t, (&la, &lb)) in a.iter().zip(b).enumerate() {
        let p = mesh.corners(t);
        let w = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        *cells.entry((la, lb)).or_default() += w;
        *ma.entry(la).or_default() += w;
        *mb.entry(lb).or_default() += w;
        total += w;
    }
    if total <= 0.0 {
        return 0.0;
    }
    let sq = |m: &BTreeMap<u32, f64>| m.values().map(|w| w * w).sum::<f64>();
    let c: f64 = cells.values().map(|w| w * w).sum();
    ((sq(&ma) + sq(&mb) - 2.0 * c) / (total * total)).max(0.0)
}

/// The measures of one labeling against a set of references, averaged over the references.
#[derive(Clone, Copy, Default)]
struct Scores {
    ri: f64,
    ri_area: f64,
    gce: f64,
    lce: f64,
    /// Mean over the references with a finite cut discrepancy; NaN when none.
    cd: f64,
    /// Whether some reference gave an infinite cut discrepancy.
    cd_infinite: bool,
    hamming: f64,
}

fn score(mesh: &Mesh, labels: &[u32], refs: &[&[u32]]) -> Result<Scores, String> {
    let mut s = Scores::default();
    let (mut cd_sum, mut cd_n) = (0.0, 0usize);
    let n = refs.len() as f64;
    for r in refs {
        let q: Quality = compare(mesh, labels, r).map_err(|e| e.to_string())?;
        s.ri += q.rand_index_error / n;
        s.ri_area += area_rand_index_error(mesh, labels, r) / n;
        s.gce += q.gce / n;
        s.lce += q.lce / n;
        s.hamming += q.hamming_distance / n;
        if q.cut_discrepancy.is_finite() {
            cd_sum += q.cut_discrepancy;
            cd_n += 1;
        } else {
            s.cd_infinite = true;
        }
    }
    s.cd = if cd_n > 0 {
        cd_sum / cd_n as f64
    } else {
        f64::NAN
    };
    Ok(s)
}

/// One setting's outcome on one mesh.
struct MeshResult {
    id: String,
    category: String,
    /// Segment count (for the humans row, the mean of the humans' counts).
    count: f64,
    /// The median of the humans' counts (for the humans row, the mean over the humans of the
    /// others' median).
    human_median: f64,
    /// 1 or 0 (for the humans row, the fraction of humans within ±2 of the others' median).
    within: f64,
    secs: Option<f64>,
    scores: Scores,
    /// GCF: the largest eigenvalues of each component's N, the automatic k's evidence.
    eigenvalues: Vec<Vec<f64>>,
}

type Outcome = Result<MeshResult, (String, String, String)>; // (id, category, error)

fn run_humans(item: &Item) -> Outcome {
    let fail = |e: String| (item.id.clone(), item.category.clone(), e);
    let h = &item.humans;
    if h.len() < 2 {
        return Err(fail("fewer than 2 human segmentations".into()));
    }
    let counts = item.human_counts();
    // Every measure is symmetric in its two labelings, so each pair is compared once.
    let m = h.len();
    let mut pair: Vec<Vec<Scores>> = vec![vec![Scores::default(); m]; m];
    for i in 0..m {
        for j in i + 1..m {
            let s = score(&item.mesh, &h[i], &[h[j].as_slice()]).map_err(fail)?;
            pair[i][j] = s;
            pair[j][i] = s;
        }
    }
    let mut acc = Scores::default();
    let (mut cd_sum, mut cd_n) = (0.0, 0usize);
    let (mut within, mut med_sum) = (0.0, 0.0);
    let n = m as f64;
    for i in 0..m {
        // Human i against the others: the means over j != i.
        let others = (m - 1) as f64;
        let row = (0..m).filter(|&j| j != i).map(|j| &pair[i][j]);
        let (mut ri, mut ri_area, mut gce, mut lce, mut hd) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut cd, mut cdn) = (0.0, 0usize);
        for s in row {
            ri += s.ri / others;
            ri_area += s.ri_area / others;
            gce += s.gce / others;
            lce += s.lce / others;
            hd += s.hamming / others;
            if s.cd.is_finite() {
                cd += s.cd;
                cdn += 1;
            } else {
                acc.cd_infinite = true;
            }
        }
        acc.ri += ri / n;
        acc.ri_area += ri_area / n;
        acc.gce += gce / n;
        acc.lce += lce / n;
        acc.hamming += hd / n;
        if cdn > 0 {
            cd_sum += cd / cdn as f64;
            cd_n += 1;
        }
        let other_counts: Vec<f64> = counts
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &c)| c as f64)
            .collect();
        let med = median(&other_counts);
        med_sum += med / n;
        if (counts[i] as f64 - med).abs() <= 2.0 {
            within += 1.0 / n;
        }
    }
    acc.cd = if cd_n > 0 {
        cd_sum / cd_n as f64
    } else {
        f64::NAN
    };
    Ok(MeshResult {
        id: item.id.clone(),
        category: item.category.clone(),
        count: counts.iter().sum::<usize>() as f64 / n,
        human_median: med_sum,
        within,
        secs: None,
        scores: acc,
        eigenvalues: vec![],
    })
}

fn finish(item: &Item, labels: &[u32], eigenvalues: Vec<Vec<f64>>, secs: f64) -> Outcome {
    let fail = |e: String| (item.id.clone(), item.category.clone(), e);
    let refs: Vec<&[u32]> = item.humans.iter().map(|h| h.as_slice()).collect();
    let scores = score(&item.mesh, labels, &refs).map_err(fail)?;
    let count = distinct(labels) as f64;
    let counts: Vec<f64> = item.human_counts().iter().map(|&c| c as f64).collect();
    let med = median(&counts);
    Ok(MeshResult {
        id: item.id.clone(),
        category: item.category.clone(),
        count,
        human_median: med,
        within: ((count - med).abs() <= 2.0) as u8 as f64,
        secs: Some(secs),
        scores,
        eigenvalues,
    })
}

/// "all", "first N per category", "ids M+1 to M+N of each category".
fn sample_name(args: &Args) -> String {
    match (args.sample, args.skip) {
        (None, 0) => "all".into(),
        (Some(n), 0) => format!("first {n} per category"),
        (None, m) => format!("all but the first {m} per category"),
        (Some(n), m) => format!("ids {} to {} of each category", m + 1, m + n),
    }
}

/// Runs one method with every k setting on one mesh; outcomes in the order of `ks`.
fn run_method(
    item: &Item,
    method: Method,
    ks: &[KSetting],
    gcf: &GcfParams,
    raw_boundaries: bool,
) -> Vec<Outcome> {
    let fail = |e: String| Err((item.id.clone(), item.category.clone(), e));
    let k_of = |k: KSetting| match k {
        KSetting::Auto => 0,
        KSetting::Human => mode(&item.human_counts()),
        KSetting::Merged {
            from,
            to_human: true,
            ..
        } => from.max(mode(&item.human_counts())),
        KSetting::Fixed(k) | KSetting::Merged { from: k, .. } => k,
    };
    // A merged setting's labels: the run's labels merged across weak boundaries.
    let merged = |k: KSetting, labels: Vec<u32>| -> gcfseg::Result<Vec<u32>> {
        let count = labels
            .iter()
            .filter(|&&l| l != gcfseg::NO_LABEL)
            .max()
            .map_or(0, |&m| m as usize + 1);
        let KSetting::Merged {
            mrad,
            relative,
            smoothed,
            protrusion,
            slices,
            to_human,
            ..
        } = k
        else {
            return Ok(labels);
        };
        let human = mode(&item.human_counts()).max(2);
        let params = MergeParams {
            min_strength: mrad as f64 / 1000.0,
            min_segments: if to_human { human } else { 2 },
            min_protrusion: protrusion as f64 / 1000.0,
            slice_protrusion: slices as f64 / 1000.0,
            // Fiedler's bands merge with their neighbours in Fiedler order only, so that the
            // cuts kept are still thresholds.
            neighbours_only: method == Method::Fiedler,
            measure: if relative {
                Strength::RelativeCrease
            } else if smoothed {
                Strength::SmoothedVertexConcavity
            } else {
                Strength::VertexConcavity
            },
        };
        let (labels, count) = merge_weak_boundaries(&item.mesh, &labels, count, &params)?;
        if !to_human || count <= human {
            return Ok(labels);
        }
        let down = MergeParams {
            min_strength: f64::INFINITY,
            min_protrusion: 0.0,
            slice_protrusion: 0.0,
            ..params
        };
        merge_weak_boundaries(&item.mesh, &labels, count, &down).map(|(l, _)| l)
    };
    match method {
        Method::Fiedler => ks
            .iter()
            .map(|&k| {
                let t = Instant::now();
                let r = catch_unwind(AssertUnwindSafe(|| {
                    let mut s = Session::new(item.mesh.clone(), usize::MAX);
                    let p = FiedlerParams {
                        k: k_of(k),
                        refine_boundaries: !raw_boundaries,
                        ..FiedlerParams::default()
                    };
                    s.fiedler_segment(&p, &mut Progress::none())
                        .and_then(|seg| merged(k, seg.face_labels.clone()))
                }));
                let secs = t.elapsed().as_secs_f64();
                match r {
                    Ok(Ok(labels)) => finish(item, &labels, vec![], secs),
                    Ok(Err(e)) => fail(e.to_string()),
                    Err(p) => fail(format!("panic: {}", panic_text(&p))),
                }
            })
            .collect(),
        Method::Gcf => {
            let mut session = Session::new(item.mesh.clone(), usize::MAX);
            let t = Instant::now();
            let metric = catch_unwind(AssertUnwindSafe(|| {
                session
                    .ensure_metric(&gcf.metric, &mut Progress::none())
                    .map(|_| ())
            }));
            let metric_secs = t.elapsed().as_secs_f64();
            match metric {
                Ok(Ok(())) => {}
                Ok(Err(e)) => return ks.iter().map(|_| fail(format!("metric: {e}"))).collect(),
                Err(p) => {
                    let e = format!("metric panic: {}", panic_text(&p));
                    return ks.iter().map(|_| fail(e.clone())).collect();
                }
            }
            ks.iter()
                .map(|&k| {
                    let t = Instant::now();
                    let r = catch_unwind(AssertUnwindSafe(|| {
                        let p = GcfParams {
                            k: k_of(k),
                            refine_boundaries: !raw_boundaries,
                            ..*gcf
                        };
                        session
                            .gcf_segment(&p, &mut Progress::none())
                            .and_then(|seg| {
                                let spectra = seg.gcf_components.iter();
                                let eigenvalues = spectra.map(|c| c.eigenvalues.clone()).collect();
                                Ok((merged(k, seg.face_labels.clone())?, eigenvalues))
                            })
                    }));
                    let secs = metric_secs + t.elapsed().as_secs_f64();
                    match r {
                        Ok(Ok((labels, eigenvalues))) => finish(item, &labels, eigenvalues, secs),
                        Ok(Err(e)) => fail(e.to_string()),
                        Err(p) => fail(format!("panic: {}", panic_text(&p))),
                    }
                })
                .collect()
        }
    }
}

/// Means of one setting over a group of meshes.
struct Aggregate {
    meshes: usize,
    failed: usize,
    ri: f64,
    ri_area: f64,
    gce: f64,
    lce: f64,
    cd: f64,
    cd_infinite: usize,
    hamming: f64,
    count: f64,
    human_median: f64,
    within: f64,
    median_secs: Option<f64>,
}

fn aggregate(outcomes: &[&Outcome]) -> Aggregate {
    let ok: Vec<&MeshResult> = outcomes.iter().filter_map(|o| o.as_ref().ok()).collect();
    let n = ok.len() as f64;
    let mean = |f: &dyn Fn(&MeshResult) -> f64| ok.iter().map(|r| f(r)).sum::<f64>() / n;
    let cds: Vec<f64> = ok
        .iter()
        .map(|r| r.scores.cd)
        .filter(|c| c.is_finite())
        .collect();
    let secs: Vec<f64> = ok.iter().filter_map(|r| r.secs).collect();
    Aggregate {
        meshes: ok.len(),
        failed: outcomes.len() - ok.len(),
        ri: mean(&|r| r.scores.ri),
        ri_area: mean(&|r| r.scores.ri_area),
        gce: mean(&|r| r.scores.gce),
        lce: mean(&|r| r.scores.lce),
        cd: cds.iter().sum::<f64>() / cds.len() as f64,
        cd_infinite: ok.iter().filter(|r| r.scores.cd_infinite).count(),
        hamming: mean(&|r| r.scores.hamming),
        count: mean(&|r| r.count),
        human_median: mean(&|r| r.human_median),
        within: mean(&|r| r.within),
        median_secs: (!secs.is_empty()).then(|| median(&secs)),
    }
}

const HEADER: &str = "| RI err | RI err (area) | GCE | LCE | cut discr. | Hamming | k | humans' k (median) | k ±2 | s / mesh (median) | meshes |";
const RULE: &str = "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|";

fn md_row(label: &str, a: &Aggregate) -> String {
    let cd = if a.cd_infinite > 0 && !a.cd.is_finite() {
        format!("– ({} ∞)", a.cd_infinite)
    } else if a.cd_infinite > 0 {
        format!("{:.4} ({} ∞)", a.cd, a.cd_infinite)
    } else {
        format!("{:.4}", a.cd)
    };
    let secs = a.median_secs.map_or("–".into(), |s| format!("{s:.2}"));
    let meshes = if a.failed > 0 {
        format!("{} ({} failed)", a.meshes, a.failed)
    } else {
        a.meshes.to_string()
    };
    format!(
        "| {label} | {:.4} | {:.4} | {:.4} | {:.4} | {cd} | {:.4} | {:.2} | {:.2} | {:.2} | {secs} | {meshes} |",
        a.ri, a.ri_area, a.gce, a.lce, a.hamming, a.count, a.human_median, a.within
    )
}

fn json_num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

fn json_str(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

fn json_agg(a: &Aggregate) -> String {
    format!(
        "{{\"meshes\": {}, \"failed\": {}, \"rand_index_error\": {}, \"rand_index_error_area\": {}, \"gce\": {}, \"lce\": {}, \"cut_discrepancy\": {}, \"cut_discrepancy_infinite\": {}, \"hamming\": {}, \"segments\": {}, \"human_median_segments\": {}, \"within_2\": {}, \"median_seconds\": {}}}",
        a.meshes,
        a.failed,
        json_num(a.ri),
        json_num(a.ri_area),
        json_num(a.gce),
        json_num(a.lce),
        json_num(a.cd),
        a.cd_infinite,
        json_num(a.hamming),
        json_num(a.count),
        json_num(a.human_median),
        json_num(a.within),
        a.median_secs.map_or("null".into(), json_num)
    )
}

fn main() {
    let args = parse_args();
    let started = Instant::now();
    let read = |name: &str| {
        let p = args.dir.join(name);
        std::fs::read_to_string(&p).unwrap_or_else(|e| usage(&format!("{}: {e}", p.display())))
    };
    let categories: BTreeMap<String, String> = read("categories.tsv")
        .lines()
        .filter_map(|l| {
            let mut f = l.split('\t');
            Some((f.next()?.trim().to_string(), f.next()?.trim().to_string()))
        })
        .collect();
    let ids: Vec<String> = read("ids.txt")
        .split_whitespace()
        .map(String::from)
        .collect();
    // Categories in order of first appearance; with --sample N the first N ids of each after
    // the first --skip M.
    let mut order: Vec<String> = Vec::new();
    let mut taken: BTreeMap<String, usize> = BTreeMap::new();
    let mut chosen: Vec<(String, String)> = Vec::new();
    for id in &ids {
        let cat = categories
            .get(id)
            .cloned()
            .unwrap_or_else(|| "unknown".into());
        if !order.contains(&cat) {
            order.push(cat.clone());
        }
        let t = taken.entry(cat.clone()).or_default();
        if *t >= args.skip && args.sample.is_none_or(|n| *t < args.skip + n) {
            chosen.push((id.clone(), cat));
        }
        *t += 1;
    }
    let mut settings: Vec<String> = vec!["humans (leave-one-out)".into()];
    for &m in &args.methods {
        for &k in &args.ks {
            let m = match m {
                Method::Gcf => "GCF",
                Method::Fiedler => "Fiedler",
            };
            settings.push(format!("{m}, {}", k.name()));
        }
    }
    eprintln!(
        "{} meshes ({}), settings: {}",
        chosen.len(),
        sample_name(&args),
        settings.join("; ")
    );
    // outcomes[setting][mesh]
    let mut outcomes: Vec<Vec<Outcome>> = (0..settings.len()).map(|_| Vec::new()).collect();
    for (i, (id, cat)) in chosen.iter().enumerate() {
        let item = match load(&args.dir, id, cat) {
            Ok(item) => item,
            Err(e) => {
                eprintln!(
                    "[{}/{}] {id} ({cat}): load failed: {e}",
                    i + 1,
                    chosen.len()
                );
                for o in &mut outcomes {
                    o.push(Err((id.clone(), cat.clone(), format!("load: {e}"))));
                }
                continue;
            }
        };
        let mut row: Vec<Outcome> = vec![
            catch_unwind(AssertUnwindSafe(|| run_humans(&item)))
                .unwrap_or_else(|p| Err((id.clone(), cat.clone(), panic_text(&p)))),
        ];
        for &m in &args.methods {
            row.extend(run_method(
                &item,
                m,
                &args.ks,
                &args.gcf,
                args.raw_boundaries,
            ));
        }
        let mut line = format!(
            "[{}/{}] {id} ({cat}, {} faces, {} humans, counts {:?}):",
            i + 1,
            chosen.len(),
            item.mesh.triangles.len(),
            item.humans.len(),
            item.human_counts()
        );
        for (name, o) in settings.iter().zip(&row) {
            match o {
                Ok(r) => {
                    let _ = write!(
                        line,
                        " {name}: k {:.1} RI {:.3} (area {:.3})",
                        r.count, r.scores.ri, r.scores.ri_area
                    );
                    if let Some(s) = r.secs {
                        let _ = write!(line, " {s:.1}s;");
                    } else {
                        line.push(';');
                    }
                }
                Err((_, _, e)) => {
                    let _ = write!(line, " {name}: FAILED {e};");
                }
            }
        }
        eprintln!("{line}");
        for (o, r) in outcomes.iter_mut().zip(row) {
            o.push(r);
        }
    }

    // Tables.
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Princeton Segmentation Benchmark, development set: {} meshes ({}) in {} categories; {:.0} s in all.\n",
        chosen.len(),
        sample_name(&args),
        order.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = writeln!(md, "## Overall\n");
    let _ = writeln!(md, "| setting {HEADER}");
    let _ = writeln!(md, "{RULE}");
    let overall: Vec<Aggregate> = outcomes
        .iter()
        .map(|o| aggregate(&o.iter().collect::<Vec<_>>()))
        .collect();
    for (name, a) in settings.iter().zip(&overall) {
        let _ = writeln!(md, "{}", md_row(name, a));
    }
    let per_cat = |s: usize, cat: &str| {
        aggregate(
            &outcomes[s]
                .iter()
                .filter(|o| match o {
                    Ok(r) => r.category == cat,
                    Err((_, c, _)) => c == cat,
                })
                .collect::<Vec<_>>(),
        )
    };
    let _ = writeln!(md, "\n## RI error per category\n");
    let _ = writeln!(md, "| category | {} |", settings.join(" | "));
    let _ = writeln!(md, "|---|{}", "---:|".repeat(settings.len()));
    for cat in &order {
        let cells: Vec<String> = (0..settings.len())
            .map(|s| format!("{:.3}", per_cat(s, cat).ri))
            .collect();
        let _ = writeln!(md, "| {cat} | {} |", cells.join(" | "));
    }
    for (s, name) in settings.iter().enumerate() {
        let _ = writeln!(md, "\n## {name}, per category\n");
        let _ = writeln!(md, "| category {HEADER}");
        let _ = writeln!(md, "{RULE}");
        for cat in &order {
            let _ = writeln!(md, "{}", md_row(cat, &per_cat(s, cat)));
        }
        let _ = writeln!(md, "{}", md_row("**all**", &overall[s]));
    }
    let failures: Vec<String> = settings
        .iter()
        .zip(&outcomes)
        .flat_map(|(name, o)| {
            o.iter().filter_map(move |r| {
                r.as_ref()
                    .err()
                    .map(|(id, cat, e)| format!("- {name}: mesh {id} ({cat}): {e}"))
            })
        })
        .collect();
    if !failures.is_empty() {
        let _ = writeln!(md, "\n## Failures\n\n{}", failures.join("\n"));
    }
    print!("{md}");

    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).expect("create the --out directory");
        std::fs::write(out.join("psb_quality.md"), &md).expect("write psb_quality.md");
        let mut js = String::from("{\n");
        let _ = writeln!(
            js,
            "  \"meshes\": {},\n  \"sample_per_category\": {},\n  \"skip_per_category\": {},\n  \"seconds\": {},\n  \"settings\": [",
            chosen.len(),
            args.sample.map_or("null".into(), |n| n.to_string()),
            args.skip,
            json_num(started.elapsed().as_secs_f64())
        );
        for (s, name) in settings.iter().enumerate() {
            let _ = writeln!(js, "    {{\"setting\": {},", json_str(name));
            let _ = writeln!(js, "     \"overall\": {},", json_agg(&overall[s]));
            let cats: Vec<String> = order
                .iter()
                .map(|c| format!("{}: {}", json_str(c), json_agg(&per_cat(s, c))))
                .collect();
            let _ = write!(js, "     \"categories\": {{{}}}", cats.join(", "));
            let errors: Vec<String> = outcomes[s]
                .iter()
                .filter_map(|o| o.as_ref().err())
                .map(|(id, _, e)| {
                    format!("{{\"id\": {}, \"error\": {}}}", json_str(id), json_str(e))
                })
                .collect();
            let _ = write!(js, ",\n     \"failures\": [{}]", errors.join(", "));
            if args.per_mesh {
                let rows: Vec<String> = outcomes[s]
                    .iter()
                    .filter_map(|o| o.as_ref().ok())
                    .map(|r| {
                        format!(
                            "{{\"id\": {}, \"category\": {}, \"segments\": {}, \"human_median_segments\": {}, \"seconds\": {}, \"rand_index_error\": {}, \"rand_index_error_area\": {}, \"gce\": {}, \"lce\": {}, \"cut_discrepancy\": {}, \"hamming\": {}, \"eigenvalues\": [{}]}}",
                            json_str(&r.id),
                            json_str(&r.category),
                            json_num(r.count),
                            json_num(r.human_median),
                            r.secs.map_or("null".into(), json_num),
                            json_num(r.scores.ri),
                            json_num(r.scores.ri_area),
                            json_num(r.scores.gce),
                            json_num(r.scores.lce),
                            json_num(r.scores.cd),
                            json_num(r.scores.hamming),
                            r.eigenvalues
                                .iter()
                                .map(|e| format!(
                                    "[{}]",
                                    e.iter().map(|&x| json_num(x)).collect::<Vec<_>>().join(", ")
                                ))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    })
                    .collect();
                let _ = write!(
                    js,
                    ",\n     \"per_mesh\": [\n       {}\n     ]",
                    rows.join(",\n       ")
                );
            }
            let _ = writeln!(js, "}}{}", if s + 1 < settings.len() { "," } else { "" });
        }
        js.push_str("  ]\n}\n");
        std::fs::write(out.join("psb_quality.json"), js).expect("write psb_quality.json");
        eprintln!("wrote {}/psb_quality.{{md,json}}", out.display());
    }
}
