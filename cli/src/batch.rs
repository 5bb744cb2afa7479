//! `gcfseg batch INPUT_DIR -o OUT_DIR`: `segment` on every mesh of a folder, several meshes at
//! once within one thread budget, resumable, with a table of what became of each mesh.
//!
//! Each mesh gets its own output folder (its path under INPUT_DIR without the extension)
//! holding what `segment` writes; its summary.json is written last and atomically, so a folder
//! with a summary.json is a finished mesh, which a later run skips (unless `--force`).

use crate::app::{EXIT_FAILURE, EXIT_USAGE, Failure, SegmentArgs, SegmentOptions, outputs};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{Value, json};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The table of a batch, written into OUT_DIR.
pub const BATCH_CSV: &str = "batch.csv";
pub const BATCH_JSON: &str = "batch.json";

/// The mesh formats `segment` reads, by extension (any case).
const MESH_EXTENSIONS: [&str; 4] = ["off", "obj", "ply", "stl"];

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// Folder of meshes (.off, .obj, .ply, .stl; subfolders too, hidden files skipped)
    pub input_dir: PathBuf,
    /// Folder for the results: one folder per mesh (its path under INPUT_DIR without the
    /// extension) with what `segment` writes, and the table batch.csv and batch.json
    #[arg(short, long, value_name = "DIR")]
    pub out: PathBuf,
    /// Meshes segmented at once (0: one per thread of the budget); the budget is --threads
    /// (0: all cores), each mesh gets budget / jobs of it
    #[arg(short, long, value_name = "N", default_value_t = 0)]
    pub jobs: usize,
    /// Segment every mesh again, also those a previous run finished
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub options: SegmentOptions,
}

/// One mesh of the batch: where it is and where its results go.
#[derive(Debug, Clone)]
struct Job {
    /// Its path under INPUT_DIR, as the table names it.
    name: String,
    path: PathBuf,
    out: PathBuf,
    bytes: u64,
}

/// What became of one mesh: a row of batch.csv.
#[derive(Debug, Clone)]
struct Row {
    mesh: String,
    output: String,
    vertices: Option<usize>,
    faces: Option<usize>,
    segments: Option<usize>,
    seconds: f64,
    status: Status,
    error: String,
    warnings: Vec<String>,
    /// The exit code the failure would have given `segment`.
    code: i32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    Segmented,
    /// Finished by an earlier run (its summary.json is there).
    Skipped,
    Failed,
}

impl Status {
    fn name(self) -> &'static str {
        match self {
            Status::Segmented => "segmented",
            Status::Skipped => "skipped",
            Status::Failed => "failed",
        }
    }
}

/// How the thread budget is shared: `jobs` meshes at once, `threads` each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    pub jobs: usize,
    pub threads: usize,
}

/// `--jobs` and `--threads` (0: their defaults) for `meshes` meshes. The core's results do not
/// depend on its thread count, so this changes how long a batch takes, not what it writes.
pub fn share_budget(jobs: usize, threads: usize, meshes: usize) -> Budget {
    let total = if threads > 0 {
        threads
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    };
    let jobs = if jobs > 0 { jobs } else { total };
    let jobs = jobs.clamp(1, meshes.max(1));
    Budget {
        jobs,
        threads: (total / jobs).max(1),
    }
}

pub fn batch(a: &BatchArgs) -> Result<(), Failure> {
    let start = Instant::now();
    if !a.input_dir.is_dir() {
        return Err(Failure::runtime(format!(
            "{}: not a folder (batch reads every mesh of a folder; segment reads one file)",
            a.input_dir.display()
        )));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Failure::runtime(format!("cannot create {}: {e}", a.out.display())))?;
    let jobs = list_meshes(&a.input_dir, &a.out)?;
    if jobs.is_empty() {
        return Err(Failure::runtime(format!(
            "{}: no mesh (.off, .obj, .ply, .stl) in it",
            a.input_dir.display()
        )));
    }
    let budget = share_budget(a.jobs, a.options.threads, jobs.len());
    let mut rows: Vec<Option<Row>> = vec![None; jobs.len()];
    let mut todo = Vec::new();
    for (i, job) in jobs.iter().enumerate() {
        match (a.force, finished_row(job)) {
            (false, Some(row)) => rows[i] = Some(row),
            _ => todo.push(i),
        }
    }
    let bar = batch_bar(todo.len(), !a.options.quiet);
    let done = run_jobs(&jobs, &todo, budget, a, &bar);
    bar.finish_and_clear();
    for (i, row) in done {
        rows[i] = Some(row);
    }
    let rows: Vec<Row> = rows.into_iter().flatten().collect();
    let seconds = start.elapsed().as_secs_f64();
    write_tables(&a.out, &rows, budget, a, seconds)?;
    report(&rows, budget, seconds, a)
}

/// Every mesh file under `dir` (sorted, hidden entries and the output folder skipped), each
/// with its output folder under `out`.
fn list_meshes(dir: &Path, out: &Path) -> Result<Vec<Job>, Failure> {
    let out_real = out.canonicalize().ok();
    let mut files = Vec::new();
    collect_meshes(dir, out_real.as_deref(), &mut files)?;
    files.sort();
    let relative: Vec<PathBuf> = files
        .iter()
        .map(|f| f.strip_prefix(dir).unwrap_or(f).to_path_buf())
        .collect();
    // Two meshes that differ only by extension (a.off, a.obj) keep it in their folder's name.
    let stem = |r: &Path| r.with_extension("");
    let mut jobs = Vec::with_capacity(files.len());
    for (path, rel) in files.iter().zip(&relative) {
        let shared = relative.iter().filter(|o| stem(o) == stem(rel)).count() > 1;
        let folder = if shared { rel.clone() } else { stem(rel) };
        jobs.push(Job {
            name: rel.display().to_string(),
            path: path.clone(),
            out: out.join(folder),
            bytes: std::fs::metadata(path).map_or(0, |m| m.len()),
        });
    }
    Ok(jobs)
}

fn collect_meshes(
    dir: &Path,
    skip: Option<&Path>,
    files: &mut Vec<PathBuf>,
) -> Result<(), Failure> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| Failure::runtime(format!("cannot read {}: {e}", dir.display())))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        if path.is_dir() {
            // The results of an earlier run may lie inside the input folder: not inputs.
            if skip.is_some() && path.canonicalize().ok().as_deref() == skip {
                continue;
            }
            collect_meshes(&path, skip, files)?;
        } else if is_mesh_file(&path) {
            files.push(path);
        }
    }
    Ok(())
}

fn is_mesh_file(path: &Path) -> bool {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .is_some_and(|e| MESH_EXTENSIONS.contains(&e.as_str()))
}

/// The row of a mesh an earlier run finished (its summary.json is complete), or None.
fn finished_row(job: &Job) -> Option<Row> {
    let text = std::fs::read_to_string(job.out.join(outputs::SUMMARY)).ok()?;
    let s: Value = serde_json::from_str(&text).ok()?;
    let count = |v: &Value| v.as_u64().map(|x| x as usize);
    Some(Row {
        mesh: job.name.clone(),
        output: job.out.display().to_string(),
        vertices: count(&s["input"]["vertices"]),
        faces: count(&s["input"]["faces"]),
        segments: count(&s["segments"]["count"]),
        seconds: s["timings_seconds"]["total"].as_f64().unwrap_or(0.0),
        status: Status::Skipped,
        error: String::new(),
        warnings: s["warnings"]
            .as_array()
            .map(|w| {
                w.iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default(),
        code: 0,
    })
}

/// Meshes done and the time left, on stderr; only on a terminal and without --quiet.
fn batch_bar(total: usize, enabled: bool) -> ProgressBar {
    if !enabled || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{bar:40}] {pos}/{len} meshes  {elapsed} elapsed, ETA {eta}  {wide_msg}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

/// Runs the meshes `todo` (indices into `jobs`) on `budget.jobs` worker threads, the largest
/// files first (a long mesh started last would leave the other workers idle); returns each
/// index with its row.
fn run_jobs(
    jobs: &[Job],
    todo: &[usize],
    budget: Budget,
    a: &BatchArgs,
    bar: &ProgressBar,
) -> Vec<(usize, Row)> {
    let mut order = todo.to_vec();
    order.sort_by_key(|&i| std::cmp::Reverse(jobs[i].bytes));
    let next = AtomicUsize::new(0);
    let rows = Mutex::new(Vec::with_capacity(order.len()));
    std::thread::scope(|scope| {
        for _ in 0..budget.jobs.min(order.len()) {
            scope.spawn(|| {
                while let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let row = run_one(&jobs[i], &a.options, budget.threads, a.force);
                    bar.suspend(|| print_problems(&row));
                    bar.set_message(row.mesh.clone());
                    bar.inc(1);
                    rows.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push((i, row));
                }
            });
        }
    });
    rows.into_inner().unwrap_or_else(|e| e.into_inner())
}

/// A mesh's failure and warnings on stderr, named by the mesh (with --quiet too).
fn print_problems(row: &Row) {
    let mut err = std::io::stderr().lock();
    if row.status == Status::Failed {
        let _ = writeln!(err, "gcfseg: error: {}: {}", row.mesh, row.error);
    }
    for w in &row.warnings {
        let _ = writeln!(err, "gcfseg: warning: {}: {w}", row.mesh);
    }
}

/// `segment` on one mesh, quietly, with `threads` threads; a panic is a failed mesh, not the
/// end of the batch.
fn run_one(job: &Job, options: &SegmentOptions, threads: usize, force: bool) -> Row {
    let start = Instant::now();
    let mut row = Row {
        mesh: job.name.clone(),
        output: job.out.display().to_string(),
        vertices: None,
        faces: None,
        segments: None,
        seconds: 0.0,
        status: Status::Failed,
        error: String::new(),
        warnings: Vec::new(),
        code: 0,
    };
    // A forced run starts by unmarking the mesh as finished, so that an interrupted one is
    // redone next time.
    if force && let Err(e) = remove_if_present(&job.out.join(outputs::SUMMARY)) {
        row.error = e;
        row.code = EXIT_FAILURE;
        return row;
    }
    let args = SegmentArgs {
        input: Some(job.path.clone()),
        out: job.out.clone(),
        options: mesh_options(options, threads, job),
    };
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        crate::app::segment_mesh(&args, false)
    }));
    row.seconds = start.elapsed().as_secs_f64();
    match result {
        Ok(Ok(o)) => {
            row.vertices = Some(o.vertices);
            row.faces = Some(o.faces);
            row.segments = Some(o.segments);
            row.warnings = o.warnings;
            row.status = Status::Segmented;
        }
        Ok(Err(f)) => {
            // The message names the file; the row names the mesh already.
            let prefix = format!("{}: ", job.path.display());
            row.error = f
                .message
                .strip_prefix(&prefix)
                .unwrap_or(&f.message)
                .to_string();
            row.code = f.code;
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            row.error = format!("internal error: {what}");
            row.code = EXIT_FAILURE;
        }
    }
    row
}

/// The batch's options for one mesh: quiet (the batch has its own bar), its share of the
/// threads, and --export-segments inside its own output folder (an absolute DIR: DIR/<mesh>).
fn mesh_options(options: &SegmentOptions, threads: usize, job: &Job) -> SegmentOptions {
    let mut o = options.clone();
    o.quiet = true;
    o.threads = threads;
    o.export_segments = options.export_segments.as_ref().map(|d| {
        if d.is_absolute() {
            d.join(Path::new(&job.name).with_extension(""))
        } else {
            job.out.join(d)
        }
    });
    o
}

fn remove_if_present(path: &Path) -> Result<(), String> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(format!("cannot remove {}: {e}", path.display()))
        }
        _ => Ok(()),
    }
}

fn write_tables(
    out: &Path,
    rows: &[Row],
    budget: Budget,
    a: &BatchArgs,
    seconds: f64,
) -> Result<(), Failure> {
    let mut csv = String::from("mesh,vertices,segments,seconds,status,error\n");
    for r in rows {
        let count = |c: Option<usize>| c.map(|x| x.to_string()).unwrap_or_default();
        csv.push_str(&format!(
            "{},{},{},{:.3},{},{}\n",
            csv_field(&r.mesh),
            count(r.vertices),
            count(r.segments),
            r.seconds,
            r.status.name(),
            csv_field(&r.error)
        ));
    }
    write_atomically(&out.join(BATCH_CSV), csv.as_bytes())?;
    let (segmented, skipped, failed) = tally(rows);
    let meshes: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "mesh": r.mesh,
                "output": r.output,
                "vertices": r.vertices,
                "faces": r.faces,
                "segments": r.segments,
                "seconds": r.seconds,
                "status": r.status.name(),
                "error": if r.error.is_empty() { Value::Null } else { json!(r.error) },
                "warnings": r.warnings,
            })
        })
        .collect();
    let table = json!({
        "gcfseg_version": env!("CARGO_PKG_VERSION"),
        "input_dir": a.input_dir.display().to_string(),
        "out": a.out.display().to_string(),
        "jobs": budget.jobs,
        "threads_per_mesh": budget.threads,
        "seconds": seconds,
        "meshes_total": rows.len(),
        "segmented": segmented,
        "skipped": skipped,
        "failed": failed,
        "meshes": meshes,
    });
    let text = serde_json::to_string_pretty(&table).unwrap_or_default() + "\n";
    write_atomically(&out.join(BATCH_JSON), text.as_bytes())
}

/// RFC 4180: a field with a comma, quote or line break is quoted, its quotes doubled.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    let partial = path.with_file_name(format!(".{name}.partial"));
    std::fs::write(&partial, bytes)
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))
}

fn tally(rows: &[Row]) -> (usize, usize, usize) {
    let n = |s: Status| rows.iter().filter(|r| r.status == s).count();
    (n(Status::Segmented), n(Status::Skipped), n(Status::Failed))
}

/// The result line on stdout (not with --quiet); a failure when any mesh failed: exit 2 when
/// one failed for bad parameters (they fail every mesh), 1 otherwise.
fn report(rows: &[Row], budget: Budget, seconds: f64, a: &BatchArgs) -> Result<(), Failure> {
    let (segmented, skipped, failed) = tally(rows);
    if !a.options.quiet {
        let mut out = std::io::stdout().lock();
        let _ = writeln!(
            out,
            "{} meshes: {segmented} segmented, {skipped} skipped (finished before), {failed} failed; {seconds:.2} s, {} at once, {} thread{} each",
            rows.len(),
            budget.jobs,
            budget.threads,
            if budget.threads == 1 { "" } else { "s" }
        );
        let _ = writeln!(
            out,
            "wrote {} and {}",
            a.out.join(BATCH_CSV).display(),
            a.out.join(BATCH_JSON).display()
        );
    }
    if failed == 0 {
        return Ok(());
    }
    let code = if rows.iter().any(|r| r.code == EXIT_USAGE) {
        EXIT_USAGE
    } else {
        EXIT_FAILURE
    };
    Err(Failure {
        message: format!(
            "{failed} of {} meshes failed (see {})",
            rows.len(),
            a.out.join(BATCH_CSV).display()
        ),
        code,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_is_shared_between_jobs() {
        assert_eq!(
            share_budget(2, 8, 20),
            Budget {
                jobs: 2,
                threads: 4
            }
        );
        assert_eq!(
            share_budget(3, 8, 20),
            Budget {
                jobs: 3,
                threads: 2
            }
        );
        assert_eq!(
            share_budget(0, 4, 20),
            Budget {
                jobs: 4,
                threads: 1
            }
        );
        // More jobs than threads: one thread each; more jobs than meshes: one job per mesh.
        assert_eq!(
            share_budget(8, 2, 20),
            Budget {
                jobs: 8,
                threads: 1
            }
        );
        assert_eq!(
            share_budget(4, 8, 2),
            Budget {
                jobs: 2,
                threads: 4
            }
        );
    }

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("a.off"), "a.off");
        assert_eq!(csv_field("x, y"), "\"x, y\"");
        assert_eq!(csv_field("say \"no\""), "\"say \"\"no\"\"\"");
    }
}
