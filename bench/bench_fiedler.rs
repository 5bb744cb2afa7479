//! Benchmark (not a test) of the Fiedler-vector computation, the Rust half of
//! `bench/run_fiedler_bench.sh`; `bench/scipy_fiedler.py` is the scipy/ARPACK half.
//!
//!     cargo run --release --example bench_fiedler -- [--repeat N] [--only KEY,KEY] [--out DIR]
//!                                                    [--meshes DIR]
//!
//! For each mesh size (10k: camelhead.off, 40k: armadillo.obj, 100k: cheburashka.off
//! subdivided twice with `support::subdivide`) the example re-invokes itself as
//! `--one KEY` in a child process, so that each size's peak memory is its own. The child
//! builds the `gcfseg::Mesh`, the unit Laplacian restricted to the (largest) connected
//! component, writes that exact problem for the Python side (`OUT/edges_KEY.npy`: the edge
//! list as little-endian u32 pairs in the solver's local numbering, unit weights, M = I) and
//! the Fiedler vector it found (`OUT/fiedler_KEY.npy`, f64), then times, `--repeat` times
//! each:
//!   * `gcfseg::numerics::eigen::smallest_nonzero_eigenpairs(&local, EIGENPAIRS, usize::MAX, ..)`
//!     (grounded Cholesky factorisation included), and
//!   * the whole `gcfseg::fiedler_segment` with default parameters (fresh spectrum cache
//!     each time, so nothing is reused between repetitions).
//!
//! Memory: the child's whole peak RSS (ru_maxrss from wait4), and the increase of the
//! child's VmHWM over its VmRSS just before each timed phase (the high-water mark is reset
//! through /proc/self/clear_refs before the phase, so mesh loading does not count; free heap
//! pages are handed back first with malloc_trim, so the baseline is what is live). The
//! parent also estimates how busy other processes kept the machine meanwhile (/proc/stat),
//! since timings on a shared 2-core machine are only as good as its idleness. The parent
//! writes everything to `OUT/rust_results.json` (OUT defaults to bench/out).

#[path = "../tests/support/mod.rs"]
mod support;

use gcfseg::fiedler::segmentation::{EIGENPAIRS, component_vertex_lists};
use gcfseg::geometry::laplacian::{LocalLaplacian, laplacian};
use gcfseg::{FiedlerParams, Progress, SpectrumCache, Weights};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

struct Case {
    key: &'static str,
    file: &'static str,
    subdivisions: usize,
    expected_vertices: usize,
}

const CASES: [Case; 3] = [
    Case {
        key: "10k",
        file: "camelhead.off",
        subdivisions: 0,
        expected_vertices: 11381,
    },
    Case {
        key: "40k",
        file: "armadillo.obj",
        subdivisions: 0,
        expected_vertices: 43243,
    },
    Case {
        key: "100k",
        file: "cheburashka.off",
        subdivisions: 2,
        expected_vertices: 106674,
    },
];

struct Args {
    repeat: usize,
    one: Option<String>,
    only: Option<Vec<String>>,
    out: PathBuf,
    meshes: PathBuf,
}

fn usage() -> ! {
    eprintln!(
        "usage: bench_fiedler [--repeat N] [--only KEY,KEY] [--out DIR] [--meshes DIR]\n\
         keys: {}",
        CASES.iter().map(|c| c.key).collect::<Vec<_>>().join(", ")
    );
    std::process::exit(2)
}

fn parse_args() -> Args {
    let root = support::project_root();
    let mut args = Args {
        repeat: 5,
        one: None,
        only: None,
        out: root.join("bench/out"),
        meshes: root.join("../shared/meshes"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| usage());
        match a.as_str() {
            "--repeat" => {
                args.repeat = value().parse().unwrap_or_else(|_| usage());
                if args.repeat == 0 {
                    usage();
                }
            }
            "--one" => args.one = Some(value()),
            "--only" => args.only = Some(value().split(',').map(str::to_owned).collect()),
            "--out" => args.out = PathBuf::from(value()),
            "--meshes" => args.meshes = PathBuf::from(value()),
            "-h" | "--help" => usage(),
            _ => usage(),
        }
    }
    args
}

fn main() {
    let args = parse_args();
    std::fs::create_dir_all(&args.out)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", args.out.display()));
    match &args.one {
        Some(key) => {
            let case = CASES
                .iter()
                .find(|c| c.key == key)
                .unwrap_or_else(|| usage());
            let json = run_one(case, &args);
            // The parent reads this line; everything else goes to stderr.
            println!("RESULT {json}");
        }
        None => run_all(&args),
    }
}

// ---------------------------------------------------------------------------------------------
// Parent: one child per size, peak RSS from wait4.

fn run_all(args: &Args) {
    let exe = std::env::current_exe().expect("current_exe");
    let cases: Vec<&Case> = CASES
        .iter()
        .filter(|c| {
            args.only
                .as_ref()
                .is_none_or(|o| o.iter().any(|k| k == c.key))
        })
        .collect();
    if cases.is_empty() {
        usage();
    }
    eprintln!(
        "gcfseg Fiedler benchmark: {} repetitions per size, single thread (Par::Seq), results in {}",
        args.repeat,
        args.out.display()
    );
    let mut results = Vec::new();
    let mut failed = false;
    let (start_busy, start) = (busy_cpu_seconds(), Instant::now());
    let mut children_cpu = 0.0;
    for case in cases {
        // Reaped below by wait4 (which also gives its rusage), not by Child::wait.
        #[allow(clippy::zombie_processes)]
        let mut child = Command::new(&exe)
            .arg("--one")
            .arg(case.key)
            .arg("--repeat")
            .arg(args.repeat.to_string())
            .arg("--out")
            .arg(&args.out)
            .arg("--meshes")
            .arg(&args.meshes)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("spawn the benchmark child");
        let mut stdout = String::new();
        child
            .stdout
            .take()
            .expect("piped stdout")
            .read_to_string(&mut stdout)
            .expect("read the child's output");
        let pid = child.id() as libc::pid_t;
        let mut status: libc::c_int = 0;
        // SAFETY: rusage is plain data; wait4 fills it for the child we spawned (and reaps it,
        // so `child` must not be waited on again).
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        assert_eq!(r, pid, "wait4: {}", std::io::Error::last_os_error());
        let ok = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
        let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        children_cpu += tv(usage.ru_utime) + tv(usage.ru_stime);
        let line = stdout.lines().find_map(|l| l.strip_prefix("RESULT "));
        match (ok, line) {
            (true, Some(json)) => {
                // ru_maxrss is in KiB on Linux.
                let peak_mb = usage.ru_maxrss as f64 / 1024.0;
                let json = json.trim_end();
                let json = format!(
                    "{},\"child_peak_rss_mb\":{}}}",
                    &json[..json.len() - 1],
                    num(peak_mb)
                );
                eprintln!("  {}: child peak RSS {:.1} MB", case.key, peak_mb);
                results.push(json);
            }
            _ => {
                eprintln!(
                    "  {}: the child failed (wait status {status:#x}); skipping this size",
                    case.key
                );
                failed = true;
            }
        }
    }
    // Cores kept busy by other processes meanwhile (the machine has 2): timings are noisy
    // when this is not near 0.
    let elapsed = start.elapsed().as_secs_f64();
    let other_load = match (start_busy, busy_cpu_seconds()) {
        (Some(a), Some(b)) => Some(((b - a - children_cpu) / elapsed).max(0.0)),
        _ => None,
    };
    if let Some(l) = other_load {
        eprintln!("  other processes kept {l:.2} cores busy on average during the run");
    }
    let path = args.out.join("rust_results.json");
    let json = format!(
        "{{\"repeat\":{},\"threads\":1,\"other_load\":{},\"cases\":[\n{}\n]}}\n",
        args.repeat,
        other_load.map_or("null".to_string(), num),
        results.join(",\n")
    );
    std::fs::write(&path, json).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    eprintln!("wrote {}", path.display());
    if failed {
        std::process::exit(1);
    }
}

// ---------------------------------------------------------------------------------------------
// Child: one size.

fn run_one(case: &Case, args: &Args) -> String {
    let path = args.meshes.join(case.file);
    let t = Instant::now();
    let mut raw = support::read_mesh(&path);
    for _ in 0..case.subdivisions {
        raw = support::subdivide(&raw);
    }
    let mesh = raw.to_mesh();
    drop(raw);
    let info = mesh.topology.info;
    let load_s = t.elapsed().as_secs_f64();
    if mesh.n_vertices() != case.expected_vertices {
        eprintln!(
            "  warning: {} has {} vertices, {} expected",
            case.file,
            mesh.n_vertices(),
            case.expected_vertices
        );
    }

    // The unit Laplacian of the connected component (the largest one, if there are several).
    let lap = laplacian(&mesh, Weights::Unit).expect("unit Laplacian");
    let lists = component_vertex_lists(&mesh);
    if lists.len() != 1 {
        eprintln!(
            "  warning: {} has {} connected components; benchmarking the largest",
            case.file,
            lists.len()
        );
    }
    let vertices = lists
        .into_iter()
        .max_by_key(|l| l.len())
        .expect("a component");
    let local = LocalLaplacian::restrict(&mesh, &lap, &vertices).expect("restrict");
    drop(lap);
    assert!(local.edges.iter().all(|&(i, j, w)| i < j && w == 1.0));
    assert!(local.mass.iter().all(|&m| m == 1.0));

    // The exact problem, for scipy.
    let edges_file = args.out.join(format!("edges_{}.npy", case.key));
    let mut bytes = Vec::with_capacity(local.edges.len() * 8);
    for &(i, j, _) in &local.edges {
        bytes.extend_from_slice(&i.to_le_bytes());
        bytes.extend_from_slice(&j.to_le_bytes());
    }
    write_npy(&edges_file, "<u4", &[local.edges.len(), 2], &bytes);
    drop(bytes);

    eprintln!(
        "  {}: {} (subdivided {}x): {} vertices, {} faces, {} edges, {} boundary edges, component n = {}",
        case.key,
        case.file,
        case.subdivisions,
        info.n_vertices,
        info.n_faces,
        info.n_edges,
        info.n_boundary_edges,
        local.n
    );

    // Phase 1: the eigen solve alone.
    release_free_memory();
    let rss_before = proc_status_kb("VmRSS");
    let hwm_reset = reset_hwm();
    let mut eig_times = Vec::with_capacity(args.repeat);
    let mut pairs = None;
    for _ in 0..args.repeat {
        drop(pairs.take()); // free the previous result before the next solve
        let t = Instant::now();
        let p = gcfseg::numerics::eigen::smallest_nonzero_eigenpairs(
            &local,
            EIGENPAIRS,
            usize::MAX,
            &mut Progress::none(),
        )
        .expect("eigen solve");
        eig_times.push(t.elapsed().as_secs_f64());
        pairs = Some(std::hint::black_box(p));
    }
    let solve_hwm = proc_status_kb("VmHWM");
    let pairs = pairs.expect("at least one repetition");
    let fiedler_file = args.out.join(format!("fiedler_{}.npy", case.key));
    let mut bytes = Vec::with_capacity(local.n * 8);
    for x in &pairs.vectors[0] {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    write_npy(&fiedler_file, "<f8", &[local.n], &bytes);
    drop(bytes);

    // Phase 2: the whole segmentation, default parameters.
    release_free_memory();
    let rss_before_seg = proc_status_kb("VmRSS");
    reset_hwm();
    let mut seg_times = Vec::with_capacity(args.repeat);
    let mut segments = 0;
    for _ in 0..args.repeat {
        let t = Instant::now();
        let seg = gcfseg::fiedler_segment(
            &mesh,
            &FiedlerParams::default(),
            &mut SpectrumCache::default(),
            usize::MAX,
            &mut Progress::none(),
        )
        .expect("fiedler_segment");
        seg_times.push(t.elapsed().as_secs_f64());
        segments = std::hint::black_box(seg).count;
    }
    let seg_hwm = proc_status_kb("VmHWM");

    let mb = |kb: Option<u64>| kb.map(|k| k as f64 / 1024.0);
    let delta = |hwm: Option<u64>, before: Option<u64>| match (hwm, before, hwm_reset) {
        (Some(h), Some(b), true) => Some(h.saturating_sub(b) as f64 / 1024.0),
        _ => None,
    };
    let solve_delta = delta(solve_hwm, rss_before);
    let seg_delta = delta(seg_hwm, rss_before_seg);
    let (eig_median, eig_min) = (median(&eig_times), min(&eig_times));
    let (seg_median, seg_min) = (median(&seg_times), min(&seg_times));
    eprintln!(
        "  {}: eigen solve median {:.4} s (min {:.4}), fiedler_segment median {:.4} s (min {:.4}), \
         lambda2 = {:.11e}, {} segments, solve peak +{} MB",
        case.key,
        eig_median,
        eig_min,
        seg_median,
        seg_min,
        pairs.values[0],
        segments,
        solve_delta.map_or("?".into(), |d| format!("{d:.1}"))
    );

    let list = |v: &[f64]| v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(",");
    let opt = |v: Option<f64>| v.map_or("null".to_string(), num);
    let abs = |p: &Path| {
        std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.to_path_buf())
            .display()
            .to_string()
    };
    format!(
        concat!(
            "{{\"key\":{},\"mesh\":{},\"subdivisions\":{},\"n_vertices\":{},\"n_faces\":{},",
            "\"n_edges\":{},\"n_components\":{},\"n_boundary_edges\":{},\"n\":{},",
            "\"laplacian_edges\":{},\"eigenpairs\":{},\"repeat\":{},\"load_s\":{},",
            "\"eig_times\":[{}],\"eig_median\":{},\"eig_min\":{},",
            "\"seg_times\":[{}],\"seg_median\":{},\"seg_min\":{},\"segments\":{},",
            "\"eigenvalues\":[{}],\"lambda2\":{},",
            "\"hwm_reset\":{},\"rss_before_solve_mb\":{},\"solve_peak_delta_mb\":{},",
            "\"rss_before_segment_mb\":{},\"segment_peak_delta_mb\":{},",
            "\"edges_file\":{},\"fiedler_file\":{}}}"
        ),
        string(case.key),
        string(case.file),
        case.subdivisions,
        info.n_vertices,
        info.n_faces,
        info.n_edges,
        info.n_components,
        info.n_boundary_edges,
        local.n,
        local.edges.len(),
        EIGENPAIRS,
        args.repeat,
        num(load_s),
        list(&eig_times),
        num(eig_median),
        num(eig_min),
        list(&seg_times),
        num(seg_median),
        num(seg_min),
        segments,
        list(&pairs.values),
        num(pairs.values[0]),
        hwm_reset,
        opt(mb(rss_before)),
        opt(solve_delta),
        opt(mb(rss_before_seg)),
        opt(seg_delta),
        string(&abs(&edges_file)),
        string(&abs(&fiedler_file)),
    )
}

// ---------------------------------------------------------------------------------------------
// Helpers.

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// A JSON number: Rust's shortest round-trip form (full precision), `null` if not finite.
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "null".into()
    }
}

fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A field of /proc/self/status in kB (VmRSS, VmHWM).
fn proc_status_kb(field: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix(field)?.strip_prefix(':'))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
}

/// CPU time spent by the whole machine outside idle and iowait, from /proc/stat, in seconds.
fn busy_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let fields: Vec<f64> = stat
        .lines()
        .next()?
        .strip_prefix("cpu ")?
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // user nice system idle iowait irq softirq steal (guest time is inside user).
    let busy: f64 = fields
        .iter()
        .take(8)
        .enumerate()
        .filter(|(i, _)| *i != 3 && *i != 4)
        .map(|(_, x)| x)
        .sum();
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64;
    Some(busy / if hz > 0.0 { hz } else { 100.0 })
}

/// Hands memory that the allocator keeps after frees back to the system, so that the RSS
/// before a phase is what is live, not what an earlier phase left cached (glibc).
fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free heap pages to the system.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// Resets the peak-RSS mark (VmHWM) to the current RSS (Linux ≥ 4.0).
fn reset_hwm() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Writes a C-ordered .npy file (format 1.0) with the given little-endian payload.
fn write_npy(path: &Path, descr: &str, shape: &[usize], data: &[u8]) {
    let shape = match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6) + version (2) + length (2) + header, padded with spaces to a multiple of 64,
    // ending in a newline.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + data.len());
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend_from_slice(data);
    std::fs::write(path, bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}
