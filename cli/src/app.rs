//! The commands: `gcfseg segment [INPUT]`, `gcfseg info INPUT`, `gcfseg distance INPUT` and
//! `gcfseg quality INPUT LABELS --ground-truth FILE` (and `gcfseg batch`, in [`crate::batch`]).

use crate::io::{self, LoadedMesh};
use crate::{demo, palette, plot, render};
use clap::{Args, Parser, Subcommand, ValueEnum};
use gcfseg::fiedler::profile::ProfileFilter;
use gcfseg::fiedler::segmentation::ComponentRun;
use gcfseg::gcf::curvature_flow::FlowParams;
use gcfseg::gcf::metric::{GcfMetric, MetricMode, MetricParams, gcf_distance};
use gcfseg::gcf::segmentation::GcfParams;
use gcfseg::geometry::geodesic_distance::InitialMetric;
use gcfseg::geometry::isotropic_remeshing::RemeshParams;
use gcfseg::segmentation::homogenised::{fiedler_segment_homogenised, gcf_segment_homogenised};
use gcfseg::{
    ErrorKind, FiedlerParams, Mesh, NO_LABEL, Progress, Segmentation, Session, Weights,
    refine_segment,
};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{Value, json};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Exit code for bad parameters (clap's own, and those the core rejects).
pub const EXIT_USAGE: i32 = 2;
/// Exit code for everything else that fails: unreadable or unsupported files, rejected
/// meshes, numerical failures, write errors.
pub const EXIT_FAILURE: i32 = 1;
/// Fiedler segments per component when neither -k nor --thresholds is given.
pub const DEFAULT_K: usize = 3;

#[derive(Parser, Debug)]
#[command(
    name = "gcfseg",
    version,
    about = "Segment triangle meshes into meaningful parts with spectral methods",
    after_help = "Exit status: 0 on success, 1 when a file cannot be read or written or the \
                  mesh is rejected, 2 for bad parameters. Errors are one line on stderr."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Segment a mesh; write a coloured PLY, labels, a picture, the profile plot and a summary
    Segment(SegmentArgs),
    /// Report what the core sees in a mesh: components, boundaries, non-manifold, degenerate
    Info(InfoArgs),
    /// Write one GCF distance field r(source, ·) (the GCF paper's Fig. 1) as vertex quality
    /// in a PLY: the initial distance evolved by the geodesic curvature flow
    Distance(DistanceArgs),
    /// Compare a face labeling with a reference (ground truth): the Princeton Segmentation
    /// Benchmark's Rand Index error, Hamming distance, consistency errors and cut discrepancy
    Quality(QualityArgs),
    /// Segment every mesh of a folder (segment's options), several at once within --threads;
    /// a second run skips the meshes already finished; writes batch.csv and batch.json. Exit
    /// status 1 when any mesh failed (the others are still finished), 2 for bad parameters
    Batch(crate::batch::BatchArgs),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Fiedler-vector segmentation (the sorted Fiedler vector cut where the mesh narrows)
    Fiedler,
    /// GCF metric segmentation (the initial distance from every vertex or landmark evolved by
    /// the geodesic curvature flow, spectral embedding, k-means)
    Gcf,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MetricArg {
    /// Geodesic distance by the heat method
    Heat,
    /// Shortest paths along mesh edges
    Dijkstra,
    /// Straight-line distance
    Euclidean,
    /// GPS distance (Laplace eigenfunctions scaled by 1/sqrt(lambda))
    Gps,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Exact up to 1500 vertices per component, landmarks above
    Auto,
    /// Every vertex is a source (8 n^2 bytes per component)
    Exact,
    /// --landmarks sources by farthest-point sampling, Nystrom extension
    Landmark,
}

/// The GCF flow's options, shared by `segment --method gcf` (and `--weights gcf`) and
/// `distance`. Defaults are the core's (`gcfseg::gcf::segmentation::GcfParams::default()`).
#[derive(Args, Debug, Clone)]
pub struct FlowArgs {
    /// GCF: the initial distance the flow starts from
    #[arg(long, value_enum, default_value_t = MetricArg::Heat)]
    pub metric: MetricArg,
    /// GCF: flow steps (the paper's 100); 0 keeps the initial distance
    #[arg(long, value_name = "N", default_value_t = FlowParams::default().iterations)]
    pub iterations: u32,
    /// GCF: time step as a fraction of a component's surface area (scale and resolution free;
    /// the paper's h on an n-vertex mesh is about this times n)
    #[arg(long, value_name = "X", allow_negative_numbers = true, default_value_t = FlowParams::default().time_step)]
    pub time_step: f64,
    /// GCF: stop early when a step changes no value by more than this times the range of the
    /// initial distance (0: run every step)
    #[arg(long, value_name = "X", allow_negative_numbers = true, default_value_t = FlowParams::default().tolerance)]
    pub tolerance: f64,
    /// GCF: strength of the curvature stopping weight that slows the flow at creases (0: off,
    /// the paper)
    #[arg(long, value_name = "X", allow_negative_numbers = true, default_value_t = FlowParams::default().feature_weight)]
    pub feature_weight: f64,
}

impl FlowArgs {
    fn initial(&self) -> InitialMetric {
        match self.metric {
            MetricArg::Heat => InitialMetric::Heat,
            MetricArg::Dijkstra => InitialMetric::Dijkstra,
            MetricArg::Euclidean => InitialMetric::Euclidean,
            MetricArg::Gps => InitialMetric::Gps,
        }
    }
    fn flow(&self) -> FlowParams {
        FlowParams {
            time_step: self.time_step,
            iterations: self.iterations,
            tolerance: self.tolerance,
            feature_weight: self.feature_weight,
        }
    }
    fn metric_name(&self) -> &'static str {
        match self.metric {
            MetricArg::Heat => "heat",
            MetricArg::Dijkstra => "dijkstra",
            MetricArg::Euclidean => "euclidean",
            MetricArg::Gps => "gps",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WeightsArg {
    /// w = 1 on every edge: topology only, for evenly sampled meshes (the paper)
    Unit,
    /// Cotangent weights with lumped mass: geometry, robust to uneven sampling
    Cotangent,
    /// The GCF affinity on the edges (computes the GCF metric first; see the GCF options)
    Gcf,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FilterArg {
    /// Moving average of |second differences| (the paper)
    AbsoluteThenAverage,
    /// |second difference at the window's scale|: cuts at both ends of a neck
    AverageThenAbsolute,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum UpArg {
    X,
    Y,
    Z,
    #[value(name = "-x")]
    NegX,
    #[value(name = "-y")]
    NegY,
    #[value(name = "-z")]
    NegZ,
}

#[derive(Args, Debug)]
pub struct SegmentArgs {
    /// Mesh file: .off, .obj, .ply (ASCII or binary), .stl (ASCII or binary); without it, a
    /// built-in mesh of three beads joined by necks
    pub input: Option<PathBuf>,
    /// Folder for the results (created when missing)
    #[arg(short, long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub options: SegmentOptions,
}

/// `segment`'s options read through the arguments (`a.method` rather than `a.options.method`).
impl std::ops::Deref for SegmentArgs {
    type Target = SegmentOptions;
    fn deref(&self) -> &SegmentOptions {
        &self.options
    }
}

/// How to segment a mesh: the options `segment` and `batch` share.
#[derive(Args, Debug, Clone)]
pub struct SegmentOptions {
    /// Segmentation method
    #[arg(long, value_enum, default_value_t = Method::Gcf)]
    pub method: Method,
    /// Segments per connected component (the paper's k); 0 chooses it per component: k-means
    /// into 15 (gcf) or 15 bands (fiedler), then merged across boundaries that are not concave
    /// creases (summary.json lists the evidence) [default: 0 for gcf, 3 for fiedler]
    #[arg(short = 'k', value_name = "K", conflicts_with = "thresholds")]
    pub k: Option<usize>,
    /// Moving-average window, as a fraction of a component's vertex count, in (0, 1); also the
    /// least fraction of vertices per segment (paper: 0.01 to 0.1)
    #[arg(long, value_name = "FRACTION", default_value_t = 0.05)]
    pub window: f64,
    /// Laplacian edge weights of the Fiedler method (gcf: the GCF affinity, which computes the
    /// GCF metric first with the GCF options)
    #[arg(long, value_enum, default_value_t = WeightsArg::Unit)]
    pub weights: WeightsArg,
    /// How the second differences of the sorted Fiedler vector are smoothed
    #[arg(long, value_enum, default_value_t = FilterArg::AbsoluteThenAverage)]
    pub filter: FilterArg,
    /// Cut at these strictly increasing Fiedler values instead of choosing k - 1 cuts (the
    /// interactive mode; read them off profile.png), e.g. --thresholds=-0.01,0.02; the cuts are
    /// then moved onto creases as any run's are, unless --raw-boundaries
    #[arg(
        long,
        value_name = "A,B,…",
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1
    )]
    pub thresholds: Option<Vec<f64>>,
    /// Split every segment into edge-connected pieces
    #[arg(long)]
    pub split_connected: bool,
    /// Keep the cuts as the method draws them (the clustering's, the bands'), instead of moving
    /// each onto the nearby path of least cost along concave creases
    #[arg(long)]
    pub raw_boundaries: bool,
    /// Cut segment SEGMENT of the result again (divide and conquer); its first piece keeps the
    /// id, the others get new ids
    #[arg(long, value_name = "SEGMENT")]
    pub refine: Option<usize>,
    /// Segments to cut the refined segment into
    #[arg(long, value_name = "K", default_value_t = 2, requires = "refine")]
    pub refine_k: usize,
    /// Most memory the segmentation may use: bytes, or with a suffix K, M, G (powers of 1024);
    /// larger work fails before allocating
    #[arg(long, value_name = "SIZE", default_value = "4G", value_parser = parse_size)]
    pub memory_limit: u64,
    /// Which axis points up in segmented.png (its views are front, right side, top and a
    /// three-quarter view): y for most graphics meshes, z for scans and CAD parts
    #[arg(long, value_enum, default_value_t = UpArg::Y)]
    pub up: UpArg,
    #[command(flatten)]
    pub flow: FlowArgs,
    /// GCF: exact (every vertex a source) or landmark metric
    #[arg(long, value_enum, default_value_t = ModeArg::Auto)]
    pub mode: ModeArg,
    /// GCF: sources per component in landmark mode (0: the core's 64)
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub landmarks: usize,
    /// GCF landmark mode: components with more vertices run their flows on an isotropic
    /// remesh of about N vertices (0: the core's 4000; "full": never)
    #[arg(long, value_name = "N|full", default_value = "0", value_parser = parse_flow_vertices)]
    pub flow_vertices: usize,
    /// GCF: sigma of the Gaussian affinity in the mesh's length unit (0: per component, half
    /// the median of the metric over pairs of vertices); landmark mode's uncut kernel uses the
    /// width that gives its landmarks exact mode's spectrum (0.8-0.95 sigma)
    #[arg(long, value_name = "X", allow_negative_numbers = true, default_value_t = GcfParams::default().sigma)]
    pub sigma: f64,
    /// GCF: worker threads for the metric (0: all cores); results do not depend on it
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// No progress bar and no result lines on the terminal (errors and warnings, such as a k
    /// clamped to what the mesh allows, still go to stderr)
    #[arg(short, long)]
    pub quiet: bool,
    /// Also write every segment as a mesh of its own into DIR (segment_0.ply, …: its faces,
    /// re-indexed, and the vertices they use) and the cut curves between segments as OBJ
    /// polylines (boundaries.obj: `l` lines, a closed curve repeats its first point)
    #[arg(long, value_name = "DIR")]
    pub export_segments: Option<PathBuf>,
    /// File format of --export-segments' meshes
    #[arg(long, value_enum, default_value_t = ExportFormat::Ply, requires = "export_segments")]
    pub export_format: ExportFormat,
    /// Remesh isotropically first (edges about L long; without =L, or L = 0, the core's
    /// default: that of an equilateral mesh of the input's area and vertex count, at most 2 %
    /// of the bounding-box diagonal), segment that, and carry the labels back to the input's
    /// own vertices and faces (closest point); with --method fiedler (unit or cotangent
    /// weights) or gcf. There is no profile.png then (the profile is the remeshed mesh's)
    #[arg(
        long,
        value_name = "L",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "0"
    )]
    pub homogenise: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// Binary PLY
    Ply,
    /// Wavefront OBJ
    Obj,
}

#[derive(Args, Debug)]
pub struct DistanceArgs {
    /// Mesh file: .off, .obj, .ply, .stl
    pub input: PathBuf,
    /// The source vertex p (0-based, in the file's vertex order)
    #[arg(long, value_name = "V")]
    pub source: usize,
    /// Folder for the results (created when missing)
    #[arg(short, long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub flow: FlowArgs,
    /// Most memory the computation may use (as for segment)
    #[arg(long, value_name = "SIZE", default_value = "4G", value_parser = parse_size)]
    pub memory_limit: u64,
    /// No progress bar and no result lines on the terminal (errors still go to stderr)
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct QualityArgs {
    /// Mesh file: .off, .obj, .ply, .stl
    pub input: PathBuf,
    /// The labeling under test: one label per face (per triangle of a triangulated polygon)
    /// per line, as `segment` writes labels.seg; the Princeton benchmark's .seg format
    pub labels: PathBuf,
    /// The reference labeling (ground truth), same format
    #[arg(long, value_name = "FILE.seg")]
    pub ground_truth: PathBuf,
    /// Print the measures as JSON
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Mesh file: .off, .obj, .ply, .stl
    pub input: PathBuf,
    /// Print the report as JSON
    #[arg(long)]
    pub json: bool,
}

/// "4G", "512M", "64k", "1.5G", "1000000" → bytes (K, M, G, T are powers of 1024; an optional
/// trailing "B" or "iB" is accepted).
pub fn parse_size(s: &str) -> Result<u64, String> {
    let not_a_size = || format!("'{s}' is not a size (e.g. 4G, 512M, 1000000)");
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let shift = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        _ => return Err(not_a_size()),
    };
    let value: f64 = number.parse().map_err(|_| not_a_size())?;
    let bytes = value * (1u64 << shift) as f64;
    if !(1.0..1.8e19).contains(&bytes) {
        return Err(format!("'{s}' is not a positive size"));
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("4G"), Ok(4 << 30));
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("1.5k"), Ok(1536));
        assert_eq!(parse_size("2GiB"), Ok(2 << 30));
        assert_eq!(parse_size("100000"), Ok(100000));
        for bad in ["lots", "", "0", "4Q", "-1G", "G"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }
}

/// An error of a command: a one-line message and the exit code.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub code: i32,
}

impl Failure {
    pub(crate) fn usage(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            code: EXIT_USAGE,
        }
    }
    pub(crate) fn runtime(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            code: EXIT_FAILURE,
        }
    }
}

impl From<io::IoError> for Failure {
    fn from(e: io::IoError) -> Self {
        Failure::runtime(e.0)
    }
}

/// A core error, named by what it is about.
fn core_failure(e: gcfseg::Error, input: &str) -> Failure {
    match e.kind {
        ErrorKind::InvalidArgument => Failure::usage(format!("bad parameter: {}", e.message)),
        ErrorKind::InvalidMesh => {
            Failure::runtime(format!("{input}: the mesh is rejected: {}", e.message))
        }
        ErrorKind::TooLarge => Failure::runtime(format!(
            "{input}: too large: {} (see --memory-limit)",
            e.message
        )),
        ErrorKind::NumericalFailure => {
            Failure::runtime(format!("{input}: numerical failure: {}", e.message))
        }
        _ => Failure::runtime(format!("{input}: {:?}: {}", e.kind, e.message)),
    }
}

/// Runs the command line on `args` (the program name first); returns the exit code. Output
/// goes to stdout, the one-line error to stderr.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind as K;
            if matches!(
                e.kind(),
                K::DisplayHelp | K::DisplayVersion | K::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == K::DisplayHelpOnMissingArgumentOrSubcommand {
                    EXIT_USAGE
                } else {
                    0
                };
            }
            // clap's message is several lines (the problem, possible values, a blank line, a
            // tip, the usage); join the lines of the problem into one.
            let rendered = e.render().to_string();
            let problem: Vec<&str> = rendered
                .lines()
                .take_while(|l| !l.trim().is_empty() && !l.starts_with("Usage:"))
                .map(str::trim)
                .collect();
            let problem = problem.join(" ");
            let problem = problem.strip_prefix("error: ").unwrap_or(&problem);
            eprintln!("gcfseg: error: {problem} (see gcfseg --help)");
            return EXIT_USAGE;
        }
    };
    let result = match &cli.command {
        Command::Segment(a) => segment(a),
        Command::Info(a) => info(a),
        Command::Distance(a) => distance(a),
        Command::Quality(a) => quality(a),
        Command::Batch(a) => crate::batch::batch(a),
    };
    match result {
        Ok(()) => 0,
        Err(f) => {
            let one_line = f.message.replace('\n', " ");
            eprintln!("gcfseg: error: {one_line}");
            f.code
        }
    }
}

/// Where the mesh came from and what it is.
struct Input {
    name: String,
    path: Option<PathBuf>,
    loaded: LoadedMesh,
}

fn load(path: Option<&Path>) -> Result<Input, Failure> {
    match path {
        Some(p) => Ok(Input {
            name: p.display().to_string(),
            path: Some(p.to_path_buf()),
            loaded: io::read_mesh(p)?,
        }),
        None => {
            let (positions, triangles) = demo::default_mesh();
            Ok(Input {
                name: "built-in beads".to_string(),
                path: None,
                loaded: LoadedMesh {
                    file_vertices: positions.len(),
                    file_faces: triangles.len(),
                    positions,
                    triangles,
                    format: io::Format::Ply,
                    binary: true,
                    polygons_triangulated: 0,
                    faces_skipped: 0,
                },
            })
        }
    }
}

/// The core's mesh from what a reader produced (the core validates it).
pub fn core_mesh(loaded: &LoadedMesh) -> gcfseg::Result<Mesh> {
    Mesh::new(
        loaded
            .positions
            .iter()
            .map(|p| DVec3::from_array(*p))
            .collect(),
        loaded.triangles.clone(),
    )
}

fn info_json(input: &Input, mesh: &Mesh) -> Value {
    let i = mesh.topology.info;
    let l = &input.loaded;
    json!({
        "name": input.name,
        "description": if input.path.is_none() { Some(demo::DEFAULT_MESH_NAME) } else { None },
        "format": l.format_label(),
        "vertices": i.n_vertices,
        "faces": i.n_faces,
        "file_faces": l.file_faces,
        "file_vertices": l.file_vertices,
        "polygons_triangulated": l.polygons_triangulated,
        "faces_skipped": l.faces_skipped,
        "edges": i.n_edges,
        "components": i.n_components,
        "boundary_edges": i.n_boundary_edges,
        "nonmanifold_edges": i.n_nonmanifold_edges,
        "nonmanifold_vertices": i.n_nonmanifold_vertices,
        "degenerate_faces": i.n_degenerate_faces,
        "duplicate_faces": i.n_duplicate_faces,
        "unreferenced_vertices": i.n_unreferenced_vertices,
        "surface_area": i.surface_area,
        "bbox_diagonal": i.bbox_diagonal,
    })
}

/// A .seg file: one non-negative integer label per line (blank lines ignored).
fn read_seg(path: &Path, n_faces: usize) -> Result<Vec<u32>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::runtime(format!("cannot read {}: {e}", path.display())))?;
    let mut labels = Vec::with_capacity(n_faces);
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let l: u32 = t.parse().map_err(|_| {
            Failure::runtime(format!(
                "{}:{}: '{t}' is not a face label (a non-negative integer)",
                path.display(),
                i + 1
            ))
        })?;
        labels.push(l);
    }
    if labels.len() != n_faces {
        return Err(Failure::runtime(format!(
            "{}: {} labels but the mesh has {n_faces} faces (triangles)",
            path.display(),
            labels.len()
        )));
    }
    Ok(labels)
}

fn quality(a: &QualityArgs) -> Result<(), Failure> {
    let input = load(Some(&a.input))?;
    let mesh = core_mesh(&input.loaded).map_err(|e| core_failure(e, &input.name))?;
    let n = mesh.triangles.len();
    let labels = read_seg(&a.labels, n)?;
    let truth = read_seg(&a.ground_truth, n)?;
    let q = gcfseg::eval::quality::compare(&mesh, &labels, &truth)
        .map_err(|e| core_failure(e, &input.name))?;
    let finite = |x: f64| {
        if x.is_finite() {
            json!(x)
        } else {
            json!("inf")
        }
    };
    let j = json!({
        "input": input.name,
        "labels": a.labels.display().to_string(),
        "ground_truth": a.ground_truth.display().to_string(),
        "faces": n,
        "segments": q.n_segments_a,
        "ground_truth_segments": q.n_segments_b,
        "rand_index_error": q.rand_index_error,
        "hamming_distance": q.hamming_distance,
        "missing_rate": q.missing_rate,
        "false_alarm_rate": q.false_alarm_rate,
        "gce": q.gce,
        "lce": q.lce,
        "cut_discrepancy": finite(q.cut_discrepancy),
        "average_radius": q.average_radius,
        "cut_vertices": q.n_cut_vertices_a,
        "ground_truth_cut_vertices": q.n_cut_vertices_b,
    });
    let mut out = std::io::stdout().lock();
    if a.json {
        let _ = writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&j).unwrap_or_default()
        );
        return Ok(());
    }
    let lines = [
        format!("input: {} ({n} faces)", input.name),
        format!(
            "segments: {} (ground truth: {})",
            q.n_segments_a, q.n_segments_b
        ),
        format!("rand index error: {:.4}", q.rand_index_error),
        format!(
            "hamming distance: {:.4} (missing rate {:.4}, false alarm rate {:.4})",
            q.hamming_distance, q.missing_rate, q.false_alarm_rate
        ),
        format!("consistency error: global {:.4}, local {:.4}", q.gce, q.lce),
        format!(
            "cut discrepancy: {:.4} (average radius {})",
            q.cut_discrepancy,
            significant(q.average_radius)
        ),
    ];
    for l in lines {
        let _ = writeln!(out, "{l}");
    }
    Ok(())
}

fn info(a: &InfoArgs) -> Result<(), Failure> {
    let input = load(Some(&a.input))?;
    let mesh = core_mesh(&input.loaded).map_err(|e| core_failure(e, &input.name))?;
    let j = info_json(&input, &mesh);
    let mut out = std::io::stdout().lock();
    if a.json {
        let _ = writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&j).unwrap_or_default()
        );
        return Ok(());
    }
    let l = &input.loaded;
    let mut lines = vec![
        format!("input: {}", input.name),
        format!("format: {}", l.format_label()),
        format!("vertices: {}", j["vertices"]),
        format!("faces: {}", j["faces"]),
    ];
    if l.format == io::Format::Stl {
        lines.push(format!(
            "STL corners merged: {} corners into {} vertices",
            l.file_vertices,
            l.positions.len()
        ));
    }
    if l.polygons_triangulated > 0 {
        lines.push(format!(
            "polygons triangulated: {} of {} faces in the file",
            l.polygons_triangulated, l.file_faces
        ));
    }
    if l.faces_skipped > 0 {
        lines.push(format!(
            "faces skipped (fewer than 3 corners): {}",
            l.faces_skipped
        ));
    }
    for (label, key) in [
        ("edges", "edges"),
        ("components", "components"),
        ("boundary edges", "boundary_edges"),
        ("non-manifold edges", "nonmanifold_edges"),
        ("non-manifold vertices", "nonmanifold_vertices"),
        ("degenerate faces", "degenerate_faces"),
        ("duplicate faces", "duplicate_faces"),
        ("unreferenced vertices", "unreferenced_vertices"),
    ] {
        lines.push(format!("{label}: {}", j[key]));
    }
    let i = mesh.topology.info;
    lines.push(format!("surface area: {}", significant(i.surface_area)));
    lines.push(format!(
        "bounding-box diagonal: {}",
        significant(i.bbox_diagonal)
    ));
    for l in lines {
        let _ = writeln!(out, "{l}");
    }
    Ok(())
}

/// Six significant digits, in the shortest form ("25.9533", "1.5e-7").
fn significant(x: f64) -> String {
    format!("{x:.5e}")
        .parse::<f64>()
        .map_or(x.to_string(), |r| r.to_string())
}

/// Time spent per progress stage, in order of first appearance.
struct StageClock {
    current: Option<String>,
    since: Instant,
    totals: Vec<(String, f64)>,
}

impl StageClock {
    fn new() -> Self {
        StageClock {
            current: None,
            since: Instant::now(),
            totals: Vec::new(),
        }
    }
    fn enter(&mut self, stage: &str) {
        if self.current.as_deref() == Some(stage) {
            return;
        }
        self.close();
        self.current = Some(stage.to_string());
    }
    fn close(&mut self) {
        let now = Instant::now();
        if let Some(s) = self.current.take() {
            let dt = (now - self.since).as_secs_f64();
            match self.totals.iter_mut().find(|(n, _)| *n == s) {
                Some((_, t)) => *t += dt,
                None => self.totals.push((s, dt)),
            }
        }
        self.since = now;
    }
}

/// A progress bar on stderr driven by the core's progress callback. It appears only when the
/// work lasts longer than half a second (a timer thread shows it, so a long first stage without
/// reports, such as a large factorisation, still gets a bar) and only when stderr is a
/// terminal; it ticks on its own while the core is busy.
struct Bar {
    bar: ProgressBar,
    finished: std::sync::Arc<std::sync::Mutex<bool>>,
}

impl Bar {
    fn new(enabled: bool) -> Self {
        let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg:>14} [{bar:40}] {percent:>3}%  {elapsed}")
                .expect("template")
                .progress_chars("=> "),
        );
        let finished = std::sync::Arc::new(std::sync::Mutex::new(false));
        if enabled && std::io::stderr().is_terminal() {
            let (bar, finished) = (bar.clone(), finished.clone());
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(500));
                let done = finished.lock().unwrap_or_else(|e| e.into_inner());
                if !*done {
                    bar.set_draw_target(ProgressDrawTarget::stderr());
                    bar.enable_steady_tick(Duration::from_millis(120));
                }
            });
        }
        Bar { bar, finished }
    }
    fn update(&self, prefix: &str, fraction: f32, stage: &str) {
        self.bar.set_message(format!("{prefix}{stage}"));
        self.bar
            .set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
    }
    /// A segmentation's warnings on stderr, one line each, above the bar (shown with --quiet
    /// too, like errors).
    fn warn(&self, warnings: &[String]) {
        self.bar.suspend(|| {
            for w in warnings {
                eprintln!("gcfseg: warning: {w}");
            }
        });
    }
    fn finish(&self) {
        let mut done = self.finished.lock().unwrap_or_else(|e| e.into_inner());
        *done = true;
        self.bar.finish_and_clear();
    }
}

fn weights_of(w: WeightsArg) -> Weights {
    match w {
        WeightsArg::Unit => Weights::Unit,
        WeightsArg::Cotangent => Weights::Cotangent,
        WeightsArg::Gcf => Weights::Gcf,
    }
}

fn filter_of(f: FilterArg) -> ProfileFilter {
    match f {
        FilterArg::AbsoluteThenAverage => ProfileFilter::AbsoluteThenAverage,
        FilterArg::AverageThenAbsolute => ProfileFilter::AverageThenAbsolute,
    }
}

/// The names of the files `segment` writes into the output folder.
pub mod outputs {
    pub const PLY: &str = "segmented.ply";
    pub const FACE_LABELS: &str = "labels.seg";
    pub const VERTEX_LABELS: &str = "vertex_labels.txt";
    pub const PICTURE: &str = "segmented.png";
    pub const PROFILE: &str = "profile.png";
    pub const REFINED_PROFILE: &str = "profile_refined.png";
    pub const SUMMARY: &str = "summary.json";
    pub const DISTANCE_PLY: &str = "distance.ply";
    pub const DISTANCE_TXT: &str = "distance.txt";
}

fn label_text(labels: &[u32]) -> String {
    let mut s = String::with_capacity(labels.len() * 3);
    for &l in labels {
        if l == NO_LABEL {
            s.push_str("-1\n");
        } else {
            s.push_str(&l.to_string());
            s.push('\n');
        }
    }
    s
}

fn sizes(labels: &[u32], count: usize) -> Vec<usize> {
    let mut s = vec![0usize; count];
    for &l in labels {
        if let Some(c) = s.get_mut(l as usize) {
            *c += 1;
        }
    }
    s
}

/// The component whose profile is plotted: the one with most vertices (the first of those).
fn main_component(seg: &Segmentation) -> Option<&ComponentRun> {
    seg.components
        .iter()
        .rev()
        .max_by_key(|c| c.spectrum.vertices.len())
}

/// summary.json lists at most this many components (their count is always given).
const LISTED_COMPONENTS: usize = 50;

/// The JSON entries of the first `LISTED_COMPONENTS` of `items`, each from its index and item.
fn first_listed<T>(items: &[T], entry: impl Fn(usize, &T) -> Value) -> Vec<Value> {
    items
        .iter()
        .take(LISTED_COMPONENTS)
        .enumerate()
        .map(|(i, c)| entry(i, c))
        .collect()
}

fn components_json(seg: &Segmentation) -> Value {
    let list = first_listed(&seg.components, |i, c| {
        json!({
            "component": i,
            "vertices": c.spectrum.vertices.len(),
            "lambda2": c.spectrum.eigenvalues.first(),
            "lambda3": c.spectrum.eigenvalues.get(1),
            "lambda2_multiplicity": c.spectrum.multiplicity,
            "window_vertices": c.profile.window,
            "cut_positions": c.cuts.positions,
            "thresholds": c.cuts.thresholds,
            "first_segment": c.first_label,
            // The automatic count (-k 0) and the paper's peak rule with its evidence, the
            // ranked candidate cuts.
            "automatic_k": c.automatic_k,
            "peak_rule_k": c.peak_rule_k(),
            "peak_level": c.peak_level,
            "peak_prominences": c.peaks.iter().take(10).map(|p| p.prominence).collect::<Vec<_>>(),
            "peak_positions": c.peaks.iter().take(10).map(|p| p.position).collect::<Vec<_>>(),
        })
    });
    use gcfseg::fiedler::segmentation::{AUTO_BANDS, FIEDLER_AUTOMATIC_MERGE as M};
    json!({
        "count": seg.components.len(),
        "listed": list.len(),
        "automatic_k_rule": format!(
            "k = 0: the profile cut into {AUTO_BANDS} bands per component, cuts moved onto concave creases, then neighbouring bands merged (weakest first) across boundaries whose mean vertex concavity (the largest concave dihedral angle at a vertex, normals smoothed over the faces' corners) is below {} rad, then neighbouring bands whose protrusion (area over boundary length squared) is below {} both, then bands whose protrusion is below {}, at least {} per component; automatic_k: the bands left (0 when k or thresholds were given)",
            M.min_strength, M.slice_protrusion, M.min_protrusion, M.min_segments
        ),
        "peak_rule_k_rule": format!(
            "1 + the ranked peaks of prominence >= {} x peak_level before the largest ratio of one prominence to the next, when that ratio is >= {} (else 1)",
            gcfseg::fiedler::profile::PEAK_FLOOR,
            gcfseg::fiedler::profile::NECK_GAP
        ),
        "list": list,
        "boundaries": boundaries_json(seg),
    })
}

/// The over-segmentation's boundaries of an automatic count and what the merge did with each.
fn boundaries_json(seg: &Segmentation) -> Value {
    let boundaries = first_listed(&seg.merged_boundaries, |_, b| {
        json!({
            "segments": [b.a, b.b],
            "strength": b.strength,
            "merged": b.merged,
        })
    });
    json!({
        "count": seg.merged_boundaries.len(),
        "listed": boundaries.len(),
        "note": "k = 0 only: the over-segmentation's labels on either side (merged ones renamed to the smaller), the strength in radians when merged or at the end, merged first in the order made",
        "list": boundaries,
    })
}

/// Per component of a GCF segmentation, the evidence of its k: the largest eigenvalues of N,
/// the log-odds gaps after them, the eigengap's k, the automatic count and the k used; and,
/// with k = 0, the over-segmentation's boundaries and what the merge did with each.
fn gcf_components_json(seg: &Segmentation) -> Value {
    use gcfseg::gcf::automatic_k::{AUTO_K_EPSILON, AUTO_K_MAX, AUTO_OVERSEGMENT, eigengaps};
    use gcfseg::segmentation::concave_merge::AUTOMATIC_MERGE;
    let list = first_listed(&seg.gcf_components, |i, c| {
        json!({
            "component": i,
            "vertices": c.n_vertices,
            "k": c.k,
            "automatic_k": c.automatic_k,
            "eigengap_k": c.eigengap_k,
            "eigenvalues": c.eigenvalues,
            "eigengaps": eigengaps(&c.eigenvalues),
        })
    });
    json!({
        "count": seg.gcf_components.len(),
        "listed": list.len(),
        "automatic_k_rule": format!(
            "k = 0: k-means into {AUTO_OVERSEGMENT} clusters per component, cuts moved onto concave creases, then merged (weakest first) across boundaries whose mean vertex concavity (the largest concave dihedral angle at a vertex, normals smoothed over the faces' corners) is below {} rad, then neighbouring segments whose protrusion (area over boundary length squared) is below {} both, then segments whose protrusion is below {}, at least {} per component; automatic_k: the segments left (0 when k was given)",
            AUTOMATIC_MERGE.min_strength,
            AUTOMATIC_MERGE.slice_protrusion,
            AUTOMATIC_MERGE.min_protrusion,
            AUTOMATIC_MERGE.min_segments
        ),
        "eigengap_k_rule": format!(
            "the k in 2..{AUTO_K_MAX} with the largest eigengap, eigengaps[i] = logit(eigenvalues[i]) - logit(eigenvalues[i + 1]), eigenvalues clamped to [{e}, 1 - {e}], 0 past the last",
            e = AUTO_K_EPSILON
        ),
        "list": list,
        "boundaries": boundaries_json(seg),
    })
}

/// The GCF parameters as the core used them (0 = the core's choice, as in the C API).
fn gcf_json(p: &GcfParams, flow: &FlowArgs, mode: ModeArg) -> Value {
    json!({
        "metric": flow.metric_name(),
        "mode": match mode {
            ModeArg::Auto => "auto",
            ModeArg::Exact => "exact",
            ModeArg::Landmark => "landmark",
        },
        "landmarks": p.metric.landmarks,
        "flow_vertices": p.metric.flow_vertex_limit(),
        "iterations": p.metric.flow.iterations,
        "time_step": p.metric.flow.time_step,
        "tolerance": p.metric.flow.tolerance,
        "feature_weight": p.metric.flow.feature_weight,
        "sigma": p.sigma,
        "dims": p.dims,
        "restarts": p.restarts,
        "seed": p.seed,
        "threads": p.metric.threads,
    })
}

/// `--flow-vertices`: a count, or "full" (flows on the mesh itself).
fn parse_flow_vertices(s: &str) -> Result<usize, String> {
    if s == "full" {
        return Ok(usize::MAX);
    }
    s.parse::<usize>()
        .map_err(|_| format!("'{s}' is neither a vertex count nor 'full'"))
}

/// What the metric stage computed, per component: exact or landmarks, sources, flow steps.
fn metric_json(m: &GcfMetric) -> Value {
    let list = first_listed(&m.components, |i, c| {
        json!({
            "component": i,
            "vertices": c.vertices.len(),
            "exact": c.exact,
            "sources": c.sources.len(),
            "flow_steps": c.steps,
            "flow_vertices": c.flow_vertices,
        })
    });
    json!({
        "bytes": m.bytes(),
        "components": m.components.len(),
        "listed": list.len(),
        "list": list,
    })
}

/// Blue (near) to red (far) through white, in 16 bands so that the level sets show as in the
/// GCF paper's Fig. 1.
fn field_colour(t: f64) -> [u8; 3] {
    if !t.is_finite() {
        return palette::NO_SEGMENT;
    }
    let t = ((t.clamp(0.0, 1.0) * 16.0).floor().min(15.0) + 0.5) / 16.0;
    let lerp = |a: [f64; 3], b: [f64; 3], u: f64| {
        [0, 1, 2].map(|i| (a[i] + (b[i] - a[i]) * u).round().clamp(0.0, 255.0) as u8)
    };
    let (blue, white, red) = (
        [49.0, 54.0, 149.0],
        [247.0, 247.0, 247.0],
        [165.0, 0.0, 38.0],
    );
    if t < 0.5 {
        lerp(blue, white, t / 0.5)
    } else {
        lerp(white, red, (t - 0.5) / 0.5)
    }
}

fn distance(a: &DistanceArgs) -> Result<(), Failure> {
    let total = Instant::now();
    let mut timings: Vec<(String, f64)> = Vec::new();
    let t = Instant::now();
    let input = load(Some(&a.input))?;
    timings.push(("read".into(), t.elapsed().as_secs_f64()));
    let t = Instant::now();
    let mesh = core_mesh(&input.loaded).map_err(|e| core_failure(e, &input.name))?;
    timings.push(("mesh".into(), t.elapsed().as_secs_f64()));
    let params = MetricParams {
        initial: a.flow.initial(),
        flow: a.flow.flow(),
        ..MetricParams::default()
    };
    let memory_limit = usize::try_from(a.memory_limit).unwrap_or(usize::MAX);
    let mut clock = StageClock::new();
    let bar = Bar::new(!a.quiet);
    let field = {
        let mut callback = |f: f32, stage: &str| {
            clock.enter(stage);
            bar.update("", f, stage);
            true
        };
        let mut progress = Progress::new(&mut callback);
        gcf_distance(&mesh, a.source, &params, memory_limit, &mut progress)
    };
    clock.close();
    bar.finish();
    let field = field.map_err(|e| core_failure(e, &input.name))?;
    timings.append(&mut clock.totals);

    let dir = &a.out;
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::runtime(format!("cannot create {}: {e}", dir.display())))?;
    let t = Instant::now();
    let finite = field.iter().copied().filter(|x| x.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
        (l.min(x), h.max(x))
    });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let rgb: Vec<[u8; 3]> = field
        .iter()
        .map(|&x| field_colour((x - lo) / span))
        .collect();
    // MeshLab's quality is a float; vertices outside the source's component get -1.
    let quality: Vec<f32> = field
        .iter()
        .map(|&x| if x.is_finite() { x as f32 } else { -1.0 })
        .collect();
    let mut ply = Vec::new();
    io::write_ply_field(
        &mut ply,
        &input.loaded.positions,
        &input.loaded.triangles,
        &rgb,
        &quality,
        &format!(
            "gcfseg GCF distance field r(p, .) from vertex {} in vertex quality ({} metric, {} flow steps)",
            a.source,
            a.flow.metric_name(),
            a.flow.iterations
        ),
    )?;
    write_file(dir, outputs::DISTANCE_PLY, &ply)?;
    let mut text = String::with_capacity(field.len() * 20);
    for x in &field {
        if x.is_finite() {
            text.push_str(&format!("{x:e}\n"));
        } else {
            text.push_str("inf\n");
        }
    }
    write_file(dir, outputs::DISTANCE_TXT, text.as_bytes())?;
    timings.push(("write".into(), t.elapsed().as_secs_f64()));
    timings.push(("total".into(), total.elapsed().as_secs_f64()));
    if !a.quiet {
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "input: {}", input.name);
        let _ = writeln!(
            out,
            "distance from vertex {} ({} metric, {} flow steps): {} to {}",
            a.source,
            a.flow.metric_name(),
            a.flow.iterations,
            significant(lo),
            significant(hi)
        );
        let seconds: Vec<String> = timings.iter().map(|(n, t)| format!("{n} {t:.3}")).collect();
        let _ = writeln!(out, "time (s): {}", seconds.join(", "));
        let _ = writeln!(
            out,
            "wrote into {}: {}, {}",
            dir.display(),
            outputs::DISTANCE_PLY,
            outputs::DISTANCE_TXT
        );
    }
    Ok(())
}

/// `--export-segments DIR`: one mesh file per segment and the cut curves in boundaries.obj.
fn export_segments(
    dir: &Path,
    mesh: &Mesh,
    seg: &Segmentation,
    format: ExportFormat,
) -> Result<(), Failure> {
    use gcfseg::segmentation::export::{segment_boundaries, segment_mesh};
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::runtime(format!("cannot create {}: {e}", dir.display())))?;
    let to_array = |v: &u32| mesh.positions[*v as usize].to_array();
    for s in 0..seg.count as u32 {
        let part =
            segment_mesh(mesh, &seg.face_labels, s).map_err(|e| Failure::runtime(e.message))?;
        let positions: Vec<[f64; 3]> = part.vertices.iter().map(to_array).collect();
        let mut bytes = Vec::new();
        let name = match format {
            ExportFormat::Ply => {
                io::write_ply(
                    &mut bytes,
                    &positions,
                    &part.triangles,
                    true,
                    None,
                    &format!("gcfseg segment {s}"),
                )?;
                format!("segment_{s}.ply")
            }
            ExportFormat::Obj => {
                io::write_obj(&mut bytes, &positions, &part.triangles)
                    .map_err(|e| Failure::runtime(e.to_string()))?;
                format!("segment_{s}.obj")
            }
        };
        write_file(dir, &name, &bytes)?;
    }
    let curves =
        segment_boundaries(mesh, &seg.face_labels).map_err(|e| Failure::runtime(e.message))?;
    let mut text = String::from(
        "# gcfseg cut curves: one `l` polyline per curve, after a comment with the labels of\n\
         # the segments on either side (the first on the left); a closed curve repeats its\n\
         # first point. Vertices are the curves' points, in order.\n",
    );
    for c in &curves {
        for &v in &c.vertices {
            let p = mesh.positions[v as usize];
            text.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
        }
    }
    let mut first = 1usize;
    for c in &curves {
        let n = c.vertices.len();
        text.push_str(&format!(
            "# segments {} {} {}\nl",
            c.labels[0],
            c.labels[1],
            if c.closed { "closed" } else { "open" }
        ));
        for i in 0..n {
            text.push_str(&format!(" {}", first + i));
        }
        if c.closed {
            text.push_str(&format!(" {first}"));
        }
        text.push('\n');
        first += n;
    }
    write_file(dir, "boundaries.obj", text.as_bytes())?;
    Ok(())
}

/// Writes `name` through a temporary file renamed into place: a reader (or a later run) sees the
/// whole file or none of it, even when this run is killed halfway.
fn write_file_atomically(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf, Failure> {
    let partial = write_file(dir, &format!(".{name}.partial"), bytes)?;
    let path = dir.join(name);
    std::fs::rename(&partial, &path)
        .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))?;
    Ok(path)
}

fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf, Failure> {
    let path = dir.join(name);
    std::fs::write(&path, bytes)
        .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))?;
    Ok(path)
}

fn segment(a: &SegmentArgs) -> Result<(), Failure> {
    segment_mesh(a, true).map(|_| ())
}

/// What `segment` made of one mesh, for `batch`'s table.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub vertices: usize,
    pub faces: usize,
    pub segments: usize,
    /// What was done instead of what was asked (as in summary.json's `warnings`).
    pub warnings: Vec<String>,
}

/// `segment` on one mesh: writes the outputs, summary.json last (complete or absent, so that a
/// folder with a summary.json holds a finished run). `warn`: print the segmentation's warnings
/// on stderr (`batch` prints them itself, named by mesh).
pub fn segment_mesh(a: &SegmentArgs, warn: bool) -> Result<Outcome, Failure> {
    let total = Instant::now();
    let gcf_method = a.method == Method::Gcf;
    if gcf_method && a.thresholds.is_some() {
        return Err(Failure::usage(
            "--thresholds cuts the Fiedler vector: it needs --method fiedler",
        ));
    }
    let k = a.k.unwrap_or(if gcf_method {
        GcfParams::default().k
    } else {
        DEFAULT_K
    });
    let mut timings: Vec<(String, f64)> = Vec::new();
    let t = Instant::now();
    let input = load(a.input.as_deref())?;
    timings.push(("read".into(), t.elapsed().as_secs_f64()));
    let dir = &a.out;
    if let Some(p) = &input.path {
        let ply = dir.join(outputs::PLY);
        if let (Ok(x), Ok(y)) = (p.canonicalize(), ply.canonicalize())
            && x == y
        {
            return Err(Failure::usage(format!(
                "{}: the input would be overwritten by the output; choose another --out",
                p.display()
            )));
        }
    }
    let t = Instant::now();
    let mesh = core_mesh(&input.loaded).map_err(|e| core_failure(e, &input.name))?;
    timings.push(("mesh".into(), t.elapsed().as_secs_f64()));

    let params = FiedlerParams {
        k,
        window: a.window,
        weights: weights_of(a.weights),
        thresholds: a.thresholds.clone(),
        split_connected: a.split_connected,
        filter: filter_of(a.filter),
        refine_boundaries: !a.raw_boundaries,
    };
    let gcf_params = GcfParams {
        metric: MetricParams {
            initial: a.flow.initial(),
            flow: a.flow.flow(),
            mode: match a.mode {
                ModeArg::Auto => MetricMode::Auto,
                ModeArg::Exact => MetricMode::Exact,
                ModeArg::Landmark => MetricMode::Landmark,
            },
            landmarks: a.landmarks,
            threads: a.threads,
            flow_vertices: a.flow_vertices,
        },
        k,
        sigma: a.sigma,
        split_connected: a.split_connected,
        refine_boundaries: !a.raw_boundaries,
        ..GcfParams::default()
    };
    let remesh = a.homogenise.map(|l| RemeshParams {
        target_edge_length: l,
        ..RemeshParams::default()
    });
    if remesh.is_some() && !gcf_method && params.weights == Weights::Gcf {
        return Err(Failure::usage(
            "--homogenise segments a remeshed mesh, whose GCF affinity is not the input's: use --weights unit or cotangent, or --method gcf",
        ));
    }
    // Homogenised, the metric is the remeshed mesh's, computed (and its parameters checked)
    // by the core.
    let needs_metric = remesh.is_none() && (gcf_method || params.weights == Weights::Gcf);
    if needs_metric {
        // Bad GCF parameters fail at once, not after the metric.
        let check = if gcf_method {
            gcf_params.validate(&mesh)
        } else {
            gcf_params.metric.validate()
        };
        check.map_err(|e| core_failure(e, &input.name))?;
    }
    let memory_limit = usize::try_from(a.memory_limit).unwrap_or(usize::MAX);
    let mut clock = StageClock::new();
    let bar = Bar::new(!a.quiet);
    let mut session = Session::new(mesh, memory_limit);
    let mut remeshed: Option<(f64, usize, usize)> = None; // L, vertices, faces
    let seg = {
        let mut callback = |f: f32, stage: &str| {
            clock.enter(stage);
            bar.update("", f, stage);
            true
        };
        let mut progress = Progress::new(&mut callback);
        let mut run = || -> gcfseg::Result<Segmentation> {
            if let Some(remesh) = &remesh {
                let h = if gcf_method {
                    gcf_segment_homogenised(
                        session.mesh(),
                        &gcf_params,
                        remesh,
                        memory_limit,
                        &mut progress,
                    )
                } else {
                    fiedler_segment_homogenised(
                        session.mesh(),
                        &params,
                        remesh,
                        memory_limit,
                        &mut progress,
                    )
                }?;
                let r = &h.remeshed;
                remeshed = Some((
                    r.target_edge_length,
                    r.mesh.n_vertices(),
                    r.mesh.triangles.len(),
                ));
                let mut seg = h.segmentation;
                // The profiles belong to the remeshed mesh: not plotted over the input's labels.
                seg.components.clear();
                return Ok(seg);
            }
            if gcf_method {
                return session.gcf_segment(&gcf_params, &mut progress).cloned();
            }
            let share = 0.9;
            let rest = if needs_metric {
                progress.within(0.0, share, |p| {
                    session.ensure_metric(&gcf_params.metric, p).map(|_| ())
                })?;
                share
            } else {
                0.0
            };
            progress.within(rest, 1.0, |p| session.fiedler_segment(&params, p).cloned())
        };
        run()
    };
    clock.close();
    let seg = seg.map_err(|e| {
        bar.finish();
        core_failure(e, &input.name)
    })?;
    // Best effort: a k the mesh cannot reach was clamped; say so, even with --quiet.
    if warn {
        bar.warn(&seg.warnings);
    }
    let metric = session.metric();
    let mesh = session.mesh();
    timings.append(&mut clock.totals);
    let first = seg;
    // Refinement cuts a segment with its own Fiedler vector: the GCF affinity does not apply.
    let refine_params = FiedlerParams {
        k: a.refine_k,
        thresholds: None,
        weights: if params.weights == Weights::Gcf {
            Weights::Unit
        } else {
            params.weights
        },
        ..params.clone()
    };
    let refined = match a.refine {
        None => None,
        Some(target) => {
            let t = Instant::now();
            let r = {
                let mut callback = |f: f32, stage: &str| {
                    bar.update("refine ", f, stage);
                    true
                };
                let mut progress = Progress::new(&mut callback);
                refine_segment(
                    mesh,
                    &first,
                    target,
                    &refine_params,
                    memory_limit,
                    &mut progress,
                )
            };
            let r = r.map_err(|e| {
                bar.finish();
                let mut f = core_failure(e, &input.name);
                f.message = format!("--refine {target}: {}", f.message);
                f
            })?;
            timings.push(("refine".into(), t.elapsed().as_secs_f64()));
            if warn {
                bar.warn(&r.warnings);
            }
            Some(r)
        }
    };
    let seg = refined.as_ref().unwrap_or(&first);
    bar.finish();

    // Outputs.
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::runtime(format!("cannot create {}: {e}", dir.display())))?;
    let loaded = &input.loaded;
    let t = Instant::now();
    let to_i32 = |l: &u32| if *l == NO_LABEL { -1 } else { *l as i32 };
    let vertex_segment: Vec<i32> = seg.vertex_labels.iter().map(to_i32).collect();
    let face_segment: Vec<i32> = seg.face_labels.iter().map(to_i32).collect();
    let vertex_rgb: Vec<[u8; 3]> = seg
        .vertex_labels
        .iter()
        .map(|&l| palette::colour(l))
        .collect();
    let face_rgb: Vec<[u8; 3]> = seg
        .face_labels
        .iter()
        .map(|&l| palette::colour(l))
        .collect();
    let mut ply = Vec::new();
    io::write_ply(
        &mut ply,
        &loaded.positions,
        &loaded.triangles,
        true,
        Some(&io::PlyLabels {
            vertex_rgb: &vertex_rgb,
            vertex_segment: &vertex_segment,
            face_rgb: &face_rgb,
            face_segment: &face_segment,
        }),
        if gcf_method {
            "gcfseg GCF segmentation: segment id in quality and segment (vertex and face)"
        } else {
            "gcfseg Fiedler segmentation: segment id in quality and segment (vertex and face)"
        },
    )?;
    write_file(dir, outputs::PLY, &ply)?;
    timings.push(("write_ply".into(), t.elapsed().as_secs_f64()));
    let t = Instant::now();
    write_file(
        dir,
        outputs::FACE_LABELS,
        label_text(&seg.face_labels).as_bytes(),
    )?;
    write_file(
        dir,
        outputs::VERTEX_LABELS,
        label_text(&seg.vertex_labels).as_bytes(),
    )?;
    timings.push(("write_labels".into(), t.elapsed().as_secs_f64()));
    if let Some(export_dir) = &a.export_segments {
        let t = Instant::now();
        export_segments(export_dir, mesh, seg, a.export_format)?;
        timings.push(("export_segments".into(), t.elapsed().as_secs_f64()));
    }

    let short_name = match &input.path {
        Some(p) => p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| input.name.clone()),
        None => input.name.clone(),
    };
    let weights_name = match a.weights {
        WeightsArg::Unit => "unit",
        WeightsArg::Cotangent => "cotangent",
        WeightsArg::Gcf => "gcf",
    };
    let how = match (&a.thresholds, a.refine) {
        (Some(t), _) => format!("{} thresholds", t.len()),
        (None, _) => format!("k = {k}"),
    };
    let refine_note = match a.refine {
        Some(s) => format!(", segment {s} refined into {}", a.refine_k),
        None => String::new(),
    };
    let method_note = if gcf_method {
        format!("GCF, {} metric", a.flow.metric_name())
    } else {
        format!("Fiedler, {weights_name} weights")
    };
    let method_note = match remeshed {
        Some((l, _, _)) => format!("{method_note}, homogenised (L = {l:.3})"),
        None => method_note,
    };
    let title = format!(
        "{short_name}: {method_note}, {how}{refine_note}: {} segments",
        seg.count
    );
    let t = Instant::now();
    let picture = render::render_segmentation(
        &loaded.positions,
        &loaded.triangles,
        &seg.face_labels,
        seg.count,
        &title,
        match a.up {
            UpArg::X => render::Up::X,
            UpArg::Y => render::Up::Y,
            UpArg::Z => render::Up::Z,
            UpArg::NegX => render::Up::NegX,
            UpArg::NegY => render::Up::NegY,
            UpArg::NegZ => render::Up::NegZ,
        },
    )
    .map_err(Failure::runtime)?;
    write_file(
        dir,
        outputs::PICTURE,
        &picture.encode_png().map_err(Failure::runtime)?,
    )?;
    timings.push(("render".into(), t.elapsed().as_secs_f64()));

    let t = Instant::now();
    let mut profiles = Vec::new();
    let plots: Vec<(&Segmentation, &str, String)> = {
        // A GCF segmentation has no Fiedler profile; its refinement has one.
        let mut v = Vec::new();
        if !gcf_method {
            v.push((
                &first,
                outputs::PROFILE,
                format!("{short_name}: Fiedler profile"),
            ));
        }
        if let Some(s) = a.refine {
            v.push((
                seg,
                outputs::REFINED_PROFILE,
                format!("{short_name}: Fiedler profile of segment {s}, refined"),
            ));
        }
        v
    };
    for (s, file, heading) in plots {
        if let Some(c) = main_component(s) {
            let n_comp = s.components.len();
            let which = if n_comp > 1 {
                let idx = s
                    .components
                    .iter()
                    .position(|x| std::ptr::eq(x, c))
                    .unwrap_or(0);
                format!(
                    " (component {idx} of {n_comp}, the largest: {} vertices)",
                    c.spectrum.vertices.len()
                )
            } else {
                format!(" ({} vertices)", c.spectrum.vertices.len())
            };
            // Colours of bands: those of the final segmentation, as in the picture.
            let image = plot::profile_plot(c, &seg.vertex_labels, &format!("{heading}{which}"))
                .map_err(Failure::runtime)?;
            write_file(dir, file, &image.encode_png().map_err(Failure::runtime)?)?;
            profiles.push(file);
        }
    }
    timings.push(("plot".into(), t.elapsed().as_secs_f64()));

    let info = info_json(&input, mesh);
    let face_sizes = sizes(&seg.face_labels, seg.count);
    let vertex_sizes = sizes(&seg.vertex_labels, seg.count);
    let mut files = vec![
        outputs::PLY,
        outputs::FACE_LABELS,
        outputs::VERTEX_LABELS,
        outputs::PICTURE,
    ];
    files.extend(profiles.iter().copied());
    files.push(outputs::SUMMARY);
    timings.push(("total".into(), total.elapsed().as_secs_f64()));
    // What the remeshing was: the L asked for (0: the default), the L used and the size of the
    // remeshed mesh that was segmented.
    let homogenise_json = match (&remesh, remeshed) {
        (Some(r), Some((l, v, f))) => json!({
            "target_edge_length": r.target_edge_length,
            "target_edge_length_used": l,
            "iterations": r.iterations,
            "feature_angle_deg": r.feature_angle_deg,
            "remeshed_vertices": v,
            "remeshed_faces": f,
        }),
        _ => Value::Null,
    };
    let fiedler_parameters = json!({
        "k": if a.thresholds.is_some() { Value::Null } else { json!(k) },
        "window": a.window,
        "weights": weights_name,
        "filter": match a.filter {
            FilterArg::AbsoluteThenAverage => "absolute-then-average",
            FilterArg::AverageThenAbsolute => "average-then-absolute",
        },
        "thresholds": a.thresholds,
        "split_connected": a.split_connected,
        "refine_boundaries": !a.raw_boundaries,
        "refine": a.refine,
        "refine_k": a.refine.map(|_| a.refine_k),
        "memory_limit": a.memory_limit,
        "homogenise": homogenise_json,
    });
    let parameters = if gcf_method {
        json!({
            "k": k,
            "split_connected": a.split_connected,
            "refine_boundaries": !a.raw_boundaries,
            "refine": a.refine,
            "refine_k": a.refine.map(|_| a.refine_k),
            "refine_window": a.refine.map(|_| a.window),
            "refine_weights": a.refine.map(|_| weights_name),
            "memory_limit": a.memory_limit,
            "homogenise": homogenise_json,
            "gcf": gcf_json(&gcf_params, &a.flow, a.mode),
        })
    } else {
        let mut p = fiedler_parameters;
        if params.weights == Weights::Gcf {
            p["gcf"] = gcf_json(&gcf_params, &a.flow, a.mode);
        }
        p
    };
    let warnings: Vec<String> = first
        .warnings
        .iter()
        .chain(refined.iter().flat_map(|r| r.warnings.iter()))
        .cloned()
        .collect();
    let summary = json!({
        "gcfseg_version": env!("CARGO_PKG_VERSION"),
        "input": info,
        "method": if gcf_method { "gcf" } else { "fiedler" },
        "parameters": parameters,
        "gcf_metric": metric.map(metric_json),
        "segments": {
            "count": seg.count,
            "faces_per_segment": face_sizes,
            "vertices_per_segment": vertex_sizes,
            "unlabelled_vertices": seg.vertex_labels.iter().filter(|&&l| l == NO_LABEL).count(),
        },
        "components": if gcf_method { Value::Null } else { components_json(&first) },
        "gcf_components": if gcf_method { gcf_components_json(&first) } else { Value::Null },
        "refined_components": refined.as_ref().map(components_json),
        // The segmentation's warnings, then the refinement's: what was done instead of what
        // was asked (a k clamped to what the mesh allows); empty when it did as asked.
        "warnings": warnings,
        "timings_seconds": timings.iter().map(|(n, t)| (n.clone(), json!(t))).collect::<serde_json::Map<String, Value>>(),
        "outputs": {
            "folder": dir.display().to_string(),
            "files": files,
            "ply_properties": "vertex and face: red green blue (uchar), quality (float, the segment id; -1 for a vertex of no face), segment (int, the same)",
        },
    });
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    write_file_atomically(dir, outputs::SUMMARY, text.as_bytes())?;
    let outcome = Outcome {
        vertices: mesh.topology.info.n_vertices,
        faces: mesh.topology.info.n_faces,
        segments: seg.count,
        warnings,
    };

    if !a.quiet {
        let mut out = std::io::stdout().lock();
        let i = mesh.topology.info;
        let name = match input.path {
            Some(_) => input.name.as_str(),
            None => demo::DEFAULT_MESH_NAME,
        };
        let _ = writeln!(out, "input: {name}");
        let _ = writeln!(
            out,
            "mesh: {} vertices, {} faces, {} component{}, {} boundary edges",
            i.n_vertices,
            i.n_faces,
            i.n_components,
            if i.n_components == 1 { "" } else { "s" },
            i.n_boundary_edges
        );
        let _ = writeln!(
            out,
            "segments: {}, faces per segment: {:?}",
            seg.count, face_sizes
        );
        let seconds: Vec<String> = timings.iter().map(|(n, t)| format!("{n} {t:.3}")).collect();
        let _ = writeln!(out, "time (s): {}", seconds.join(", "));
        let _ = writeln!(out, "wrote into {}: {}", dir.display(), files.join(", "));
    }
    Ok(outcome)
}
