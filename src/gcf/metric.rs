//! The GCF metric R (the GCF paper's Sect. 3.2): for each source p, the initial distance
//! d(p, ·) evolved by the curvature flow into r(p, ·), per connected component.
//!
//! Rows: R(p, x) = |r(p, x) − r(p, p)|. The flow is a motion of level sets that also moves the
//! source's own value (its bulb flattens up to the level of the nearest neck), so the raw r has
//! no zero diagonal; taking it relative to the source keeps R a dissimilarity with R(p, p) = 0
//! and W(p, p) = 1, as eq. (3.12) assumes ("W varies in (0, 1]").
//!
//! Exact mode: every vertex is a source, R is n × n (8 n² bytes), symmetrised (R + Rᵀ)/2.
//! Landmark mode: m sources by farthest-point sampling (Dijkstra distances), R is m × n: its
//! m × m landmark block symmetrised, every other entry the mean ½(R(l, x) + R̂(x, l)) of the
//! row's value and an estimate of the reverse one from the fields of the landmarks near x
//! (`reverse_estimate`; with rows R(l, ·) alone, landmark labels agreed with exact ones on
//! 78 % of the decimated knight's vertices, with the estimate on 99.8 %). The spectral stage
//! extends it by Nyström. Each landmark also carries the number of vertices nearest to it
//! (`ComponentMetric::source_weights`), so that the default σ is the median over vertex pairs,
//! as in exact mode (`spectral_embedding::default_sigma`). A component of more than
//! `flow_vertices` vertices (default `DEFAULT_FLOW_VERTICES`) has its flows run on a proxy:
//! its isotropic remesh with about that many vertices (`isotropic_remeshing`; only creases
//! above `PROXY_FEATURE_ANGLE_DEG` kept, unless the curvature weight is on). The landmarks
//! are chosen there and the reverse estimate made there; each row is carried back to the
//! component's own vertices by barycentric interpolation at their closest points on the
//! proxy, and each landmark becomes the component vertex nearest to it. The flow's cost
//! grows faster than n, and what it resolves — which part a vertex belongs to, where the
//! necks are — is a coarse-scale feature: a 100k-vertex mesh then costs about what a 4k one
//! does, plus the remeshing.
//!
//! Sources run in parallel, one per thread (each with its own numeric factor on the shared
//! symbolic analysis): every row is computed by the same sequential code whatever the thread
//! count, so R is bit-for-bit the same on 1 or 16 threads. Exact mode runs its sources in
//! groups of up to 8 neighbouring vertices, one group per thread (`grouped_curvature_flow`:
//! one preconditioner and vectorised solves for the group; each field is solved to the same
//! tolerance, so it differs from `gcf_distance`'s by the solver tolerance only); the groups
//! depend on the mesh alone. Progress is reported, and a cancel noticed, on the calling
//! thread; workers stop within one flow step.
//!
//! Why one long file: exact and landmark mode share the component setup, the worker pool, the
//! proxy path with its numerical fallback and the carrying back of rows; about a tenth is
//! tests.

use crate::error::{Error, ErrorKind, Result, try_vec};
use crate::gcf::curvature_flow::{Flow, FlowParams, FlowWorkspace};
use crate::gcf::grouped_flow::{GroupWorkspace, source_groups};
use crate::geometry::geodesic_distance::{DistanceSolver, EdgeGraph, InitialMetric};
use crate::geometry::isotropic_remeshing::{RemeshParams, SurfaceLocator, isotropic_remesh};
use crate::geometry::mesh::{Mesh, NO_LABEL};
use crate::geometry::surface_operators::SurfaceOperators;
use crate::numerics::sparse_cholesky::CholeskyPattern;
use crate::progress::Progress;
use crate::segmentation::export::segment_mesh;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MetricMode {
    /// Exact for components up to `AUTO_EXACT_MAX_VERTICES`, landmarks above.
    Auto,
    Exact,
    Landmark,
}

/// Largest component `MetricMode::Auto` computes exactly.
pub const AUTO_EXACT_MAX_VERTICES: usize = 1500;
/// Landmarks per component when the caller gives 0.
pub const DEFAULT_LANDMARKS: usize = 64;
/// Landmark mode's flows run on a proxy of about this many vertices for larger components,
/// when the caller gives 0 (see the module doc).
pub const DEFAULT_FLOW_VERTICES: usize = 4000;
/// The smallest proxy a caller may ask for: below it the remesh loses whole parts.
pub const MIN_FLOW_VERTICES: usize = 200;
/// Remeshing rounds that build the proxy (the remesher's default is 10; from a finer mesh the
/// first rounds, which collapse, do most of the work).
const PROXY_REMESH_ROUNDS: usize = 5;
/// Dihedral angle above which the proxy keeps an edge as a crease (the remesher never
/// collapses one, so every crease vertex of the component stays). 90°: a CAD part's edges stay,
/// while the many 30°–90° edges of a scanned or decimated surface no longer pin the remesh.
/// Measured, asked for 4000 vertices: armadillo10k's proxy had 6358 vertices at
/// the remesher's default 30° and 3657 at 90°, its landmark segmentation took 11.5 s and 4.8 s
/// end to end, and its labels agreed with exact mode's on 99.8 % and 99.3 % (k = 6); horse10k
/// 4560 / 3835 vertices, 99.3 / 99.2 %; camelhead 4000 / 3812, 99.2 / 99.0 % (k = 4). With the
/// curvature weight β on, the remesher's default: β reads the creases off the proxy.
const PROXY_FEATURE_ANGLE_DEG: f64 = 90.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricParams {
    pub initial: InitialMetric,
    pub flow: FlowParams,
    pub mode: MetricMode,
    /// Landmarks per component in landmark mode (0: `DEFAULT_LANDMARKS`).
    pub landmarks: usize,
    /// Worker threads (0: all cores). Results do not depend on it.
    pub threads: usize,
    /// Landmark mode: components with more vertices run their flows on a proxy of about this
    /// many (0: `DEFAULT_FLOW_VERTICES`; `usize::MAX`: never).
    pub flow_vertices: usize,
}

impl Default for MetricParams {
    fn default() -> Self {
        MetricParams {
            initial: InitialMetric::Heat,
            flow: FlowParams::default(),
            mode: MetricMode::Auto,
            landmarks: 0,
            threads: 0,
            flow_vertices: 0,
        }
    }
}

impl MetricParams {
    pub fn validate(&self) -> Result<()> {
        self.flow.validate()?;
        if self.flow_vertices > 0 && self.flow_vertices < MIN_FLOW_VERTICES {
            return Err(Error::invalid_argument(format!(
                "flow_vertices is {}; at least {MIN_FLOW_VERTICES} (0: {DEFAULT_FLOW_VERTICES})",
                self.flow_vertices
            )));
        }
        if self.threads > 1024 {
            return Err(Error::invalid_argument(format!(
                "threads is {}; at most 1024",
                self.threads
            )));
        }
        Ok(())
    }

    /// Two parameter sets give the same metric (threads do not matter).
    pub fn same_metric(&self, other: &MetricParams) -> bool {
        MetricParams {
            threads: 0,
            ..*self
        } == MetricParams {
            threads: 0,
            ..*other
        }
    }

    /// The proxy size of landmark mode (see `flow_vertices`).
    pub fn flow_vertex_limit(&self) -> usize {
        if self.flow_vertices > 0 {
            self.flow_vertices
        } else {
            DEFAULT_FLOW_VERTICES
        }
    }

    /// Threads the metric and the clustering use: `threads`, or every core when it is 0.
    pub fn thread_count(&self) -> usize {
        if self.threads > 0 {
            self.threads
        } else {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        }
    }
}

/// R of one component, in its local numbering.
pub struct ComponentMetric {
    /// Local vertex l is mesh vertex `vertices[l]`.
    pub vertices: Vec<u32>,
    /// Local ids of the sources (rows of `rows`): all vertices in exact mode.
    pub sources: Vec<u32>,
    pub exact: bool,
    /// sources.len() × n, row-major: R(source, x).
    pub rows: Vec<f64>,
    /// How many of the component's vertices each source stands for: 1 each in exact mode; in
    /// landmark mode the vertices nearest to the landmark (its Voronoi cell by the sampling's
    /// graph distances). The default σ's median weights each row by it (`default_sigma`).
    pub source_weights: Vec<f64>,
    /// Flow steps taken, summed over sources.
    pub steps: u64,
    /// Vertices of the surface the flows ran on: the component's, or its proxy's.
    pub flow_vertices: usize,
}

pub struct GcfMetric {
    pub params: MetricParams,
    pub components: Vec<ComponentMetric>,
    pub n_vertices: usize,
    /// What the computation did other than asked (a fallback path taken), in words a person
    /// can read. Empty when it did as asked.
    pub warnings: Vec<String>,
}

impl GcfMetric {
    pub fn bytes(&self) -> usize {
        self.components.iter().map(|c| c.rows.len() * 8).sum()
    }
}

/// Sorted vertex lists of the mesh's components.
pub fn component_vertices(mesh: &Mesh) -> Vec<Vec<u32>> {
    let mut lists = vec![Vec::new(); mesh.topology.n_components];
    for (v, &c) in mesh.topology.vertex_component.iter().enumerate() {
        if c != NO_LABEL {
            lists[c as usize].push(v as u32);
        }
    }
    lists
}

fn is_exact(params: &MetricParams, n: usize) -> bool {
    match params.mode {
        MetricMode::Exact => true,
        MetricMode::Landmark => false,
        MetricMode::Auto => n <= AUTO_EXACT_MAX_VERTICES,
    }
}

fn landmark_count(params: &MetricParams, n: usize) -> usize {
    let m = if params.landmarks > 0 {
        params.landmarks
    } else {
        DEFAULT_LANDMARKS
    };
    m.min(n)
}

/// Bytes the metric of this mesh will take, before anything is computed.
pub fn metric_bytes(mesh: &Mesh, params: &MetricParams) -> usize {
    component_vertices(mesh)
        .iter()
        .map(|c| {
            let n = c.len();
            let rows = if is_exact(params, n) {
                n
            } else {
                landmark_count(params, n)
            };
            rows.saturating_mul(n).saturating_mul(8)
        })
        .fold(0usize, usize::saturating_add)
}

pub fn compute_gcf_metric(
    mesh: &Mesh,
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<GcfMetric> {
    params.validate()?;
    let needed = metric_bytes(mesh, params);
    if needed > memory_limit {
        let n = mesh.n_vertices();
        return Err(Error::too_large(format!(
            "the GCF metric of this {n}-vertex mesh in {} mode needs {needed} bytes ({}), over the memory limit of {memory_limit} bytes: {}",
            match params.mode {
                MetricMode::Exact => "exact",
                MetricMode::Landmark => "landmark",
                MetricMode::Auto => "auto",
            },
            if params.mode == MetricMode::Exact {
                "8 bytes × n² per component"
            } else {
                "8 bytes × sources × n per component"
            },
            if params.mode == MetricMode::Landmark {
                "use fewer landmarks or raise the limit"
            } else {
                "use landmark mode or raise the limit"
            }
        )));
    }
    let lists = component_vertices(mesh);
    let total: usize = lists.iter().map(|c| c.len()).sum::<usize>().max(1);
    let mut done = 0usize;
    let mut components = Vec::with_capacity(lists.len());
    let mut warnings = Vec::new();
    for vertices in lists {
        let (a, b) = (
            done as f32 / total as f32,
            (done + vertices.len()) as f32 / total as f32,
        );
        done += vertices.len();
        let c = progress.within(a, b, |p| {
            component_metric(
                mesh,
                vertices,
                params,
                memory_limit - needed,
                &mut warnings,
                p,
            )
        })?;
        check_metric(&c)?;
        components.push(c);
    }
    Ok(GcfMetric {
        params: *params,
        components,
        n_vertices: mesh.n_vertices(),
        warnings,
    })
}

/// The metric stage's check: every entry of R finite, or a numerical failure naming the first
/// that is not (by mesh vertex ids).
pub fn check_metric(c: &ComponentMetric) -> Result<()> {
    let n = c.vertices.len();
    match c.rows.iter().position(|r| !r.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Error::numerical(format!(
            "metric: R(source {}, vertex {}) is not finite ({}) in the {}-vertex component of vertex {}{}",
            c.vertices[c.sources[k / n] as usize],
            c.vertices[k % n],
            c.rows[k],
            n,
            c.vertices[0],
            if c.flow_vertices < n {
                format!(", flowed on a proxy of {} vertices", c.flow_vertices)
            } else {
                String::new()
            }
        ))),
    }
}

/// Everything one component's sources share.
struct ComponentSetup {
    ops: SurfaceOperators,
    pattern: CholeskyPattern,
}

fn setup(mesh: &Mesh, vertices: &[u32], memory_limit: usize) -> Result<ComponentSetup> {
    let ops = SurfaceOperators::new(mesh, vertices)?;
    let pattern = CholeskyPattern::new(ops.n, &ops.edges, memory_limit)?;
    Ok(ComponentSetup { ops, pattern })
}

fn component_metric(
    mesh: &Mesh,
    vertices: Vec<u32>,
    params: &MetricParams,
    memory_limit: usize,
    warnings: &mut Vec<String>,
    progress: &mut Progress,
) -> Result<ComponentMetric> {
    let n = vertices.len();
    let exact = is_exact(params, n);
    if n < 3 || mesh_faces_have_no_area(mesh, &vertices) {
        // No surface to flow on (an isolated edge or a degenerate patch): the metric is 0.
        let sources: Vec<u32> = if exact {
            (0..n as u32).collect()
        } else {
            (0..landmark_count(params, n) as u32).collect()
        };
        let rows = try_vec(sources.len() * n, 0.0, "GCF metric")?;
        let source_weights = vec![1.0; sources.len()];
        return Ok(ComponentMetric {
            vertices,
            sources,
            exact,
            rows,
            source_weights,
            steps: 0,
            flow_vertices: n,
        });
    }
    if !exact && n > params.flow_vertex_limit() {
        // A proxy whose flows fail numerically is retried once at twice the size, then the
        // flows run on the component itself (within the memory limit), and the warnings say so.
        let mut target = params.flow_vertex_limit();
        let mut failure: Option<Error> = None;
        while target < n {
            match proxy_metric(mesh, &vertices, target, params, memory_limit, progress) {
                Ok(None) => break, // no usable proxy: the component itself, as asked for
                Ok(Some(c)) => {
                    if let Some(e) = failure {
                        warnings.push(format!(
                            "the GCF flows of the {n}-vertex component of vertex {} failed numerically on its proxy ({}); they ran on a finer proxy of {} vertices instead",
                            vertices[0], e.message, c.flow_vertices
                        ));
                    }
                    return Ok(c);
                }
                Err(e) if e.kind == ErrorKind::NumericalFailure && failure.is_none() => {
                    failure = Some(e);
                    target = target.saturating_mul(2);
                }
                Err(e) if e.kind == ErrorKind::NumericalFailure => {
                    failure = Some(e);
                    break;
                }
                Err(e) => return Err(e),
            }
        }
        if let Some(e) = failure {
            warnings.push(format!(
                "the GCF flows of the {n}-vertex component of vertex {} failed numerically on its proxy ({}); they ran on the component itself instead",
                vertices[0], e.message
            ));
        }
    }
    let s = setup(mesh, &vertices, memory_limit)?;
    progress.report(0.0, "gcf-setup")?;
    let (sources, rows, steps, source_weights) = if exact {
        let sources: Vec<u32> = (0..n as u32).collect();
        let (mut rows, steps) = exact_rows(&s, params, memory_limit, progress)?;
        relative_to_sources(&mut rows, &sources, n);
        symmetrise(&mut rows, &sources, n);
        (sources, rows, steps, vec![1.0; n])
    } else {
        let l = landmark_rows(&s, params, memory_limit, progress)?;
        let weights = cell_sizes(&l.nearest, l.sources.len());
        (l.sources, l.rows, l.steps, weights)
    };
    Ok(ComponentMetric {
        vertices,
        sources,
        exact,
        rows,
        source_weights,
        steps,
        flow_vertices: n,
    })
}

/// Landmark mode on a proxy of about `target` vertices (see `build_proxy`), checked finite
/// (`check_metric`); None when no usable proxy comes out.
fn proxy_metric(
    mesh: &Mesh,
    vertices: &[u32],
    target: usize,
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Option<ComponentMetric>> {
    let Some(proxy) = progress.within(0.0, 0.05, |p| {
        p.report(0.0, "gcf-proxy")?;
        let creases = if params.flow.feature_weight > 0.0 {
            RemeshParams::default().feature_angle_deg
        } else {
            PROXY_FEATURE_ANGLE_DEG
        };
        build_proxy(mesh, vertices, target, creases)
    })?
    else {
        return Ok(None);
    };
    let c = progress.within(0.05, 1.0, |p| {
        landmarks_on_proxy(mesh, vertices.to_vec(), &proxy, params, memory_limit, p)
    })?;
    #[cfg(test)]
    if tests::FAIL_PROXY_BELOW.with(|f| proxy.n_vertices() < f.get()) {
        return Err(Error::numerical(
            "metric: a test's injected failure on the proxy",
        ));
    }
    check_metric(&c)?;
    Ok(Some(c))
}

/// Landmark mode's result on one surface (the component, or its proxy).
struct LandmarkRows {
    sources: Vec<u32>,
    /// R̄(l, ·) of `reverse_estimate`, sources.len() × n.
    rows: Vec<f64>,
    steps: u64,
    /// The landmark (index into `sources`) nearest to each vertex by the sampling's graph
    /// distances, ties to the first.
    nearest: Vec<u32>,
}

/// Landmark mode on one surface (the component, or its proxy): farthest-point landmarks, their
/// evolved fields, and the rows R̄(l, ·) of `reverse_estimate`.
fn landmark_rows(
    s: &ComponentSetup,
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<LandmarkRows> {
    let n = s.ops.n;
    let m = landmark_count(params, n);
    // The sampling's graph distances are kept for the reverse estimate: as many bytes as the
    // rows, for the duration of the flows.
    let bytes = m.saturating_mul(n).saturating_mul(8);
    if bytes > memory_limit {
        return Err(Error::too_large(format!(
            "the landmark distances of a {n}-vertex component need {bytes} bytes, over the memory limit"
        )));
    }
    let (sources, distances) =
        farthest_point_sampling_with_distances(&EdgeGraph::new(&s.ops), n, m)?;
    let (mut rows, steps) = evolved_rows(s, &sources, params, memory_limit, progress)?;
    reverse_estimate(&mut rows, &sources, &distances, n);
    let nearest = nearest_landmarks(&distances, sources.len(), n);
    Ok(LandmarkRows {
        sources,
        rows,
        steps,
        nearest,
    })
}

/// For each of n vertices, the index of the nearest of m landmarks by `distances` (m × n,
/// row-major); ties to the first.
fn nearest_landmarks(distances: &[f64], m: usize, n: usize) -> Vec<u32> {
    (0..n)
        .map(|x| {
            (0..m)
                .min_by(|&a, &b| distances[a * n + x].total_cmp(&distances[b * n + x]))
                .unwrap_or(0) as u32
        })
        .collect()
}

/// Vertices per landmark from each vertex's nearest landmark (m landmarks).
fn cell_sizes(nearest: &[u32], m: usize) -> Vec<f64> {
    let mut sizes = vec![0.0; m];
    for &a in nearest {
        sizes[a as usize] += 1.0;
    }
    sizes
}

/// Raw evolved fields r(source, ·) of every source (rows of the setup's n vertices, not yet
/// relative to their sources), and the flow steps taken. Each source flows alone (landmarks
/// are far apart, so they share nothing).
fn evolved_rows(
    s: &ComponentSetup,
    sources: &[u32],
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<(Vec<f64>, u64)> {
    let groups: Vec<Vec<u32>> = (0..sources.len() as u32).map(|k| vec![k]).collect();
    grouped_rows(s, sources, &groups, params, memory_limit, progress)
}

/// Exact mode's raw fields from every vertex of the setup, flowed in `source_groups`.
fn exact_rows(
    s: &ComponentSetup,
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<(Vec<f64>, u64)> {
    let sources: Vec<u32> = (0..s.ops.n as u32).collect();
    let groups = source_groups(s.ops.n, &s.ops.edges)?;
    grouped_rows(s, &sources, &groups, params, memory_limit, progress)
}

/// The raw fields of `sources`, flowed by groups (indices into `sources`; a group of one flows
/// alone), and the flow steps taken.
fn grouped_rows(
    s: &ComponentSetup,
    sources: &[u32],
    groups: &[Vec<u32>],
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<(Vec<f64>, u64)> {
    let solver = DistanceSolver::new(params.initial, &s.ops, &s.pattern, memory_limit, progress)?;
    let flow = Flow::new(&s.ops, &s.pattern, params.flow);
    let mut rows = try_vec(sources.len() * s.ops.n, 0.0f64, "GCF metric")?;
    let steps = run_sources(
        s,
        &solver,
        &flow,
        sources,
        groups,
        &mut rows,
        params.thread_count(),
        progress,
    )?;
    Ok((rows, steps))
}

/// Exact mode's flow on a sample of its groups (`groups` of them, evenly spread over the
/// largest component), on the parameters' threads: the sources flowed and the steps taken.
/// For benchmarks: exact mode's time per source and iteration without its n² hour.
#[doc(hidden)]
pub fn exact_flow_sample(
    mesh: &Mesh,
    params: &MetricParams,
    groups: usize,
) -> Result<(usize, u64)> {
    params.validate()?;
    let vertices = component_vertices(mesh)
        .into_iter()
        .max_by_key(|c| c.len())
        .unwrap_or_default();
    let s = setup(mesh, &vertices, usize::MAX)?;
    let all = source_groups(s.ops.n, &s.ops.edges)?;
    let count = groups.clamp(1, all.len().max(1));
    let sample: Vec<Vec<u32>> = (0..count)
        .map(|g| all[g * all.len() / count].clone())
        .collect();
    let mut sources = Vec::new();
    let mut local = Vec::new();
    for group in &sample {
        local.push((sources.len() as u32..(sources.len() + group.len()) as u32).collect());
        sources.extend_from_slice(group);
    }
    let (_, steps) = grouped_rows(
        &s,
        &sources,
        &local,
        params,
        usize::MAX,
        &mut Progress::none(),
    )?;
    Ok((sources.len(), steps))
}

/// The proxy of a component: its isotropic remesh with about `target` vertices (edge length
/// of an equilateral mesh of that size, eq. of `default_target_edge_length`). None when the
/// remesh is not one component of at least `MIN_FLOW_VERTICES` vertices (a component held
/// together by a non-manifold vertex can fall apart), or not smaller than the component: the
/// flows then run on the component. Edges sharper than `crease_angle_deg` stay as creases.
fn build_proxy(
    mesh: &Mesh,
    vertices: &[u32],
    target: usize,
    crease_angle_deg: f64,
) -> Result<Option<Mesh>> {
    let component = mesh.topology.vertex_component[vertices[0] as usize];
    let faces: Vec<u32> = mesh
        .triangles
        .iter()
        .map(|t| {
            if mesh.topology.vertex_component[t[0] as usize] == component {
                0
            } else {
                NO_LABEL
            }
        })
        .collect();
    let piece = segment_mesh(mesh, &faces, 0)?;
    let positions = piece
        .vertices
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let sub = Mesh::new(positions, piece.triangles)?;
    let area = sub.topology.info.surface_area;
    let length = (2.0 * area / (3f64.sqrt() * target as f64)).sqrt();
    if !(length.is_finite() && length > 0.0) {
        return Ok(None);
    }
    let remesh = RemeshParams {
        target_edge_length: length,
        iterations: PROXY_REMESH_ROUNDS,
        feature_angle_deg: crease_angle_deg,
    };
    let proxy = isotropic_remesh(&sub, &remesh)?.mesh;
    let info = proxy.topology.info;
    // A remesh that keeps creases can come out larger than asked, even larger than the mesh
    // (with the curvature weight on, creases above 30° are kept: the decimated knight, 502
    // vertices, asked for 300, gave 527): then the mesh itself is both cheaper and exact.
    let usable = info.n_components == 1
        && info.n_unreferenced_vertices == 0
        && proxy.n_vertices() >= MIN_FLOW_VERTICES
        && proxy.n_vertices() < vertices.len();
    Ok(usable.then_some(proxy))
}

/// Landmark rows of a component computed on its proxy and carried back (see the module doc).
fn landmarks_on_proxy(
    mesh: &Mesh,
    vertices: Vec<u32>,
    proxy: &Mesh,
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<ComponentMetric> {
    let n = vertices.len();
    let np = proxy.n_vertices();
    let all: Vec<u32> = (0..np as u32).collect();
    let s = setup(proxy, &all, memory_limit)?;
    // The reverse estimate is made on the proxy, where the fields were computed and the
    // landmarks are vertices; the carry-back below is linear in the rows and keeps it.
    let LandmarkRows {
        sources: proxy_sources,
        rows: proxy_rows,
        steps,
        nearest: proxy_nearest,
    } = landmark_rows(&s, params, memory_limit, progress)?;
    // Each landmark becomes the component vertex nearest to it; two landmarks on one vertex
    // (possible only where the proxy is finer than the mesh) keep the first, which also takes
    // over the other's cell (`kept_as`).
    let mut sources: Vec<u32> = Vec::with_capacity(proxy_sources.len());
    let mut kept: Vec<usize> = Vec::with_capacity(proxy_sources.len());
    let mut kept_as: Vec<u32> = Vec::with_capacity(proxy_sources.len());
    for (a, &ps) in proxy_sources.iter().enumerate() {
        let at = proxy.positions[ps as usize];
        let nearest = (0..n)
            .min_by(|&x, &y| {
                let dx = mesh.positions[vertices[x] as usize].distance_squared(at);
                let dy = mesh.positions[vertices[y] as usize].distance_squared(at);
                dx.total_cmp(&dy)
            })
            .expect("a component has vertices") as u32;
        match sources.iter().position(|&s| s == nearest) {
            Some(b) => kept_as.push(b as u32),
            None => {
                kept_as.push(sources.len() as u32);
                sources.push(nearest);
                kept.push(a);
            }
        }
    }
    let m = sources.len();
    let mut rows = try_vec(m * n, 0.0f64, "GCF metric")?;
    // Each component vertex stands in the cell of the landmark nearest to the proxy vertex
    // with the largest barycentric coordinate of its closest point.
    let mut source_weights = vec![0.0; m];
    let cell = (proxy.topology.info.surface_area / np as f64).sqrt();
    let locator = SurfaceLocator::new(&proxy.positions, &proxy.triangles, cell);
    for (x, &v) in vertices.iter().enumerate() {
        let hit = locator.closest(mesh.positions[v as usize]).ok_or_else(|| {
            Error::new(
                crate::ErrorKind::Internal,
                "the proxy surface has no triangle",
            )
        })?;
        let t = proxy.triangles[hit.face as usize];
        let corner = (0..3)
            .max_by(|&i, &j| hit.bary[i].total_cmp(&hit.bary[j]))
            .expect("a triangle has corners");
        let cell = kept_as[proxy_nearest[t[corner] as usize] as usize];
        source_weights[cell as usize] += 1.0;
        for (row, &a) in rows.chunks_mut(n).zip(&kept) {
            let pr = &proxy_rows[a * np..(a + 1) * np];
            row[x] = (0..3).map(|i| hit.bary[i] * pr[t[i] as usize]).sum();
        }
    }
    // The landmark block is the proxy's own, exactly symmetric with a zero diagonal
    // (`reverse_estimate`): a landmark is its vertex. Interpolated at that vertex's closest
    // point it was not, where the fields are steepest (at the sources): on PSB vase 365 one
    // landmark's R to itself came out 0.058, 2400 σ, which made its self-affinity 0 and its
    // Nyström degree 0.
    for (ka, &a) in kept.iter().enumerate() {
        for (kb, &b) in kept.iter().enumerate() {
            rows[ka * n + sources[kb] as usize] = proxy_rows[a * np + proxy_sources[b] as usize];
        }
    }
    Ok(ComponentMetric {
        vertices,
        sources,
        exact: false,
        rows,
        source_weights,
        steps,
        flow_vertices: np,
    })
}

fn mesh_faces_have_no_area(mesh: &Mesh, vertices: &[u32]) -> bool {
    let first = vertices[0];
    let c = mesh.topology.vertex_component[first as usize];
    !mesh.triangles.iter().enumerate().any(|(t, tri)| {
        mesh.topology.vertex_component[tri[0] as usize] == c && !mesh.is_degenerate(t)
    })
}

/// r(p, ·) of one source: φ0 from the initial metric, evolved (raw: `relative_to_sources` or
/// `reverse_estimate` makes the rows of R from it).
fn source_row<'a>(
    s: &ComponentSetup,
    solver: &DistanceSolver,
    flow: &Flow<'a>,
    source: usize,
    row: &mut [f64],
    ws: &mut FlowWorkspace<'a>,
    keep_going: &dyn Fn() -> bool,
) -> Result<u32> {
    solver.distances(&s.ops, source, row, &mut ws.solve)?;
    flow.evolve(row, ws, keep_going)
}

/// The rows of one group of sources: φ0 of each, evolved together (raw, as `source_row`).
fn group_rows<'a>(
    s: &ComponentSetup,
    solver: &DistanceSolver,
    flow: &Flow<'a>,
    sources: &[u32],
    group: &mut [(usize, &mut [f64])],
    ws: &mut GroupWorkspace<'a>,
    keep_going: &dyn Fn() -> bool,
) -> Result<u64> {
    for (k, row) in group.iter_mut() {
        solver.distances(&s.ops, sources[*k] as usize, row, &mut ws.solve)?;
    }
    let mut fields: Vec<&mut [f64]> = group.iter_mut().map(|(_, row)| &mut **row).collect();
    flow.evolve_group(&mut fields, ws, keep_going)
}

/// Computes every source's row, group by group; each thread takes the next group from a
/// shared queue when it is done with one (each group's arithmetic is sequential and its own,
/// so the result does not depend on which thread takes it, nor on the thread count; a fixed
/// round-robin deal left one thread idle while the other finished its share). The calling
/// thread takes groups too and reports progress between its flow steps.
#[allow(clippy::too_many_arguments)]
fn run_sources(
    s: &ComponentSetup,
    solver: &DistanceSolver,
    flow: &Flow,
    sources: &[u32],
    groups: &[Vec<u32>],
    rows: &mut [f64],
    threads: usize,
    progress: &mut Progress,
) -> Result<u64> {
    let n = s.ops.n;
    let threads = threads.clamp(1, groups.len().max(1));
    let mut unassigned: Vec<Option<&mut [f64]>> = rows.chunks_mut(n).map(Some).collect();
    type Group<'r> = Vec<(usize, &'r mut [f64])>;
    let queue: Vec<Group> = groups
        .iter()
        .map(|group| {
            group
                .iter()
                .map(|&k| {
                    let row = unassigned[k as usize]
                        .take()
                        .expect("a source in two groups");
                    (k as usize, row)
                })
                .collect()
        })
        .collect();
    let queue = std::sync::Mutex::new(queue.into_iter());
    // Nothing can panic while the lock is held, but a poisoned queue is still a queue.
    let next_group = || queue.lock().unwrap_or_else(|e| e.into_inner()).next();
    let stop = AtomicBool::new(false);
    let finished = AtomicUsize::new(0);
    let total = sources.len() as f32;
    let take_groups = |keep_going: &dyn Fn() -> bool| -> Result<u64> {
        let mut single: Option<FlowWorkspace> = None;
        let mut grouped: Option<GroupWorkspace> = None;
        let mut steps = 0u64;
        while let Some(mut group) = next_group() {
            if !keep_going() {
                return Err(Error::cancelled("gcf-flow"));
            }
            let result = if let [(k, row)] = group.as_mut_slice() {
                let ws = match &mut single {
                    Some(ws) => ws,
                    None => single.insert(flow.workspace()?),
                };
                source_row(s, solver, flow, sources[*k] as usize, row, ws, keep_going)
                    .map(u64::from)
            } else {
                let ws = match &mut grouped {
                    Some(ws) => ws,
                    None => grouped.insert(flow.group_workspace()?),
                };
                group_rows(s, solver, flow, sources, &mut group, ws, keep_going)
            };
            match result {
                Ok(st) => steps += st,
                Err(e) => {
                    stop.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            finished.fetch_add(group.len(), Ordering::Relaxed);
        }
        Ok(steps)
    };
    let progress = std::cell::RefCell::new(progress);
    // Once stopped (a cancel, or a worker's error) the caller's callback is not called again.
    let report = || {
        if stop.load(Ordering::Relaxed) {
            return false;
        }
        let f = finished.load(Ordering::Relaxed) as f32 / total;
        if progress.borrow_mut().report(f, "gcf-flow").is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        !stop.load(Ordering::Relaxed)
    };
    let worker_keep_going = || !stop.load(Ordering::Relaxed);
    let (take_groups, worker_keep_going) = (&take_groups, &worker_keep_going);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (1..threads)
            .map(|_| scope.spawn(move || take_groups(worker_keep_going)))
            .collect();
        let mut result = take_groups(&report);
        while handles.iter().any(|h| !h.is_finished()) {
            report();
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        for h in handles {
            match h.join() {
                Ok(Ok(st)) => result = result.map(|x| x + st),
                Ok(Err(e)) => {
                    if result.is_ok() || e.kind != crate::ErrorKind::Cancelled {
                        result = Err(e);
                    }
                }
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        if result.is_ok() && stop.load(Ordering::Relaxed) {
            result = Err(Error::cancelled("gcf-flow"));
        }
        result
    })
}

/// R(p, x) = |r(p, x) − r(p, p)| of every row (see the module doc).
fn relative_to_sources(rows: &mut [f64], sources: &[u32], n: usize) {
    for (row, &p) in rows.chunks_mut(n).zip(sources) {
        let base = row[p as usize];
        row.iter_mut().for_each(|x| *x = (*x - base).abs());
    }
}

/// Width of the reverse estimate's weights, as a fraction of the landmarks' covering radius
/// (see `reverse_estimate`). Measured: the relative RMS error of R̂(x, l) against the exact
/// R(x, l) is smallest near 1/3 (knight, 64 landmarks: 0.066 at 1/2, 0.058 at 1/3, 0.061 at
/// 1/4; spot 0.078, 0.069, 0.076; beads 0.034, 0.032, 0.037).
const REVERSE_WIDTH: f64 = 1.0 / 3.0;
/// Landmarks farther than the nearest one by more than this many widths get no weight
/// (their weight would be below e^−12.5 ≈ 4e-6 of the nearest's).
const REVERSE_SUPPORT: f64 = 5.0;

/// Landmark mode's rows from the raw fields r(l, ·) of the landmarks (m × n, in place):
/// R̄(l, x) = ½ (R(l, x) + R̂(x, l)), landmark mode's form of the paper's R ← ½(R + Rᵀ)
/// (Sect. 3.2); the landmark block, where both directions are known, is exactly (R + Rᵀ)/2.
///
/// Why: the flow is far from symmetric (Σ|R − Rᵀ|/ΣR = 0.53 on the decimated knight), and
/// exact mode averages R(p, x) with R(x, p). Landmark rows R(l, ·) alone gave labels that
/// agree with the exact ones on 78 % of the knight's vertices, while Nyström fed the
/// symmetrised exact rows at the same landmarks gives 99.8 %: what was missing is R(x, l) =
/// |r_x(l) − r_x(x)| for x off the landmarks, which needs the field from x. It is estimated by
/// interpolating *fields*, not values: the evolved fields from nearby sources are nearly the
/// same function up to an offset (the flow makes r_s nearly a function of which part of the
/// surface a point is in, eq. 3.6 and Fig. 1, and nearby sources see the same parts), so
/// r_x ≈ Σ_a w_a(x) r_{l_a} with Σ w_a = 1 and
///
/// ```text
/// R̂(x, l) = |Σ_a w_a(x) (r_{l_a}(l) − r_{l_a}(x))|,
/// ```
///
/// the reference value taken at x in every field, so that each field's offset cancels.
/// Weights w_a(x) ∝ exp(−(g_a(x) − g_min(x))² / 2h²): g the graph distances of the
/// farthest-point sampling, g_min the nearest landmark's, h = `REVERSE_WIDTH` × the covering
/// radius max_x g_min(x); continuous across the landmarks' Voronoi boundaries, and nearly all
/// on one landmark next to it.
///
/// Measured against exact labels (after matching labels; `bench/landmark_symmetry_check.rs`):
/// decimated knight (k = 6) at 32 / 64 / 128 landmarks 0.994 / 0.998 / 1.0 (rows R(l, ·) alone
/// 0.936 / 0.783 / 0.779); spot (k = 5) at 32 / 64 / 128 0.988 / 0.990 / 0.993 (0.974 / 0.976 /
/// 0.980), beads 0.999–1.0 (0.986). The estimates that lost: the nearest landmark's value
/// R(l(x), l) (Voronoi) 0.849 / 0.936 / 0.992 on the knight; its field relative to x,
/// |r_{l(x)}(l) − r_{l(x)}(x)|, 0.926 / 0.994 / 0.998; the antisymmetric part
/// R(l', l) − R(l, l') interpolated to x, 0.924 / 0.922 / 0.992; averaging values,
/// Σ w |r_{l_a}(l) − r_{l_a}(x)|, as good with these weights but 0.783 at 32 landmarks with
/// Shepard weights of the 6 nearest on heat-method distances; weights damped by the metric,
/// exp(−R(l_a, x)²/2σ²), no better. On a proxy the estimate is made there
/// (`landmarks_on_proxy`).
fn reverse_estimate(rows: &mut [f64], sources: &[u32], distances: &[f64], n: usize) {
    let m = sources.len();
    let mut landmark_of = vec![u32::MAX; n];
    for (a, &l) in sources.iter().enumerate() {
        landmark_of[l as usize] = a as u32;
    }
    // Raw fields at the landmarks, F[a][b] = r_{l_a}(l_b), before any column is rewritten.
    let block: Vec<f64> = (0..m * m)
        .map(|k| rows[(k / m) * n + sources[k % m] as usize])
        .collect();
    let nearest: Vec<f64> = (0..n)
        .map(|x| {
            (0..m)
                .map(|a| distances[a * n + x])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let radius = nearest.iter().copied().fold(0.0, f64::max);
    let h = REVERSE_WIDTH * radius;
    let mut weights: Vec<(usize, f64)> = Vec::with_capacity(m);
    let mut column = vec![0.0; m];
    for x in 0..n {
        if landmark_of[x] != u32::MAX {
            continue; // the block, below
        }
        weights.clear();
        for a in 0..m {
            let g = distances[a * n + x] - nearest[x];
            // h = 0 only when every vertex lies on a landmark: the nearest ones alone.
            if g <= REVERSE_SUPPORT * h {
                let w = if h > 0.0 {
                    (-(g * g) / (2.0 * h * h)).exp()
                } else {
                    1.0
                };
                weights.push((a, w));
            }
        }
        let total: f64 = weights.iter().map(|&(_, w)| w).sum();
        for (a, c) in column.iter_mut().enumerate() {
            *c = rows[a * n + x];
        }
        let at_x: f64 = weights.iter().map(|&(a, w)| w * column[a]).sum::<f64>() / total;
        for b in 0..m {
            let at_l: f64 = weights
                .iter()
                .map(|&(a, w)| w * block[a * m + b])
                .sum::<f64>()
                / total;
            let forward = (column[b] - block[b * m + b]).abs();
            rows[b * n + x] = 0.5 * (forward + (at_l - at_x).abs());
        }
    }
    // The block: both directions are known, (R + Rᵀ)/2 as in `symmetrise`.
    for a in 0..m {
        for b in 0..m {
            let forward = (block[a * m + b] - block[a * m + a]).abs();
            let backward = (block[b * m + a] - block[b * m + b]).abs();
            rows[a * n + sources[b] as usize] = 0.5 * (forward + backward);
        }
    }
}

/// (R + Rᵀ)/2 over the rows that have both entries: all of R in exact mode, the landmark block
/// in landmark mode.
fn symmetrise(rows: &mut [f64], sources: &[u32], n: usize) {
    for a in 0..sources.len() {
        for b in a + 1..sources.len() {
            let (ia, ib) = (a * n + sources[b] as usize, b * n + sources[a] as usize);
            let mean = 0.5 * (rows[ia] + rows[ib]);
            rows[ia] = mean;
            rows[ib] = mean;
        }
    }
}

/// m sources spread over the surface, and the graph distances from each (row-major, chosen ×
/// n): the first is the vertex farthest from vertex 0, each next one the vertex farthest from
/// those chosen (graph distance; ties to the smallest index). Fewer than m when every vertex
/// is chosen.
pub fn farthest_point_sampling_with_distances(
    graph: &EdgeGraph,
    n: usize,
    m: usize,
) -> Result<(Vec<u32>, Vec<f64>)> {
    let mut distances = Vec::new();
    distances
        .try_reserve_exact(m.saturating_mul(n))
        .map_err(|_| Error::too_large("landmark distances: out of memory"))?;
    let mut chosen = Vec::with_capacity(m);
    let mut nearest = vec![f64::INFINITY; n];
    let mut d = vec![0.0; n];
    graph.dijkstra(0, &mut d);
    let mut next = argmax(&d);
    while chosen.len() < m {
        chosen.push(next as u32);
        graph.dijkstra(next, &mut d);
        distances.extend_from_slice(&d);
        for (a, &b) in nearest.iter_mut().zip(&d) {
            *a = a.min(b);
        }
        next = argmax(&nearest);
        if nearest[next] <= 0.0 {
            break; // every vertex is a landmark already
        }
    }
    Ok((chosen, distances))
}

fn argmax(x: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in x.iter().enumerate() {
        if v > x[best] {
            best = i;
        }
    }
    best
}

/// One evolved field r(p, ·) over the mesh (the paper's Fig. 1), raw — not relative to p —
/// so that its level sets can be drawn; `iterations` = 0 gives the initial distance.
/// Vertices outside p's component (and unreferenced ones) get +∞.
pub fn gcf_distance(
    mesh: &Mesh,
    source: usize,
    params: &MetricParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Vec<f64>> {
    params.validate()?;
    if source >= mesh.n_vertices() {
        return Err(Error::invalid_argument(format!(
            "source vertex {source} is out of range: the mesh has {} vertices",
            mesh.n_vertices()
        )));
    }
    let c = mesh.topology.vertex_component[source];
    if c == NO_LABEL {
        return Err(Error::invalid_argument(format!(
            "source vertex {source} is referenced by no triangle"
        )));
    }
    let vertices = component_vertices(mesh).swap_remove(c as usize);
    let mut out = try_vec(mesh.n_vertices(), f64::INFINITY, "distance field")?;
    let local = vertices
        .binary_search(&(source as u32))
        .expect("source in its component");
    if vertices.len() < 3 || mesh_faces_have_no_area(mesh, &vertices) {
        for &v in &vertices {
            out[v as usize] = 0.0;
        }
        return Ok(out);
    }
    let s = setup(mesh, &vertices, memory_limit)?;
    let solver = DistanceSolver::new(params.initial, &s.ops, &s.pattern, memory_limit, progress)?;
    let flow = Flow::new(&s.ops, &s.pattern, params.flow);
    let mut row = vec![0.0; s.ops.n];
    let mut ws = flow.workspace()?;
    solver.distances(&s.ops, local, &mut row, &mut ws.solve)?;
    let cancelled = std::cell::Cell::new(false);
    let total = params.flow.iterations.max(1) as f32;
    let step = std::cell::Cell::new(0u32);
    let progress_cell = std::cell::RefCell::new(progress);
    let keep_going = || {
        let k = step.get();
        step.set(k + 1);
        if progress_cell
            .borrow_mut()
            .report(k as f32 / total, "gcf-flow")
            .is_err()
        {
            cancelled.set(true);
        }
        !cancelled.get()
    };
    flow.evolve(&mut row, &mut ws, &keep_going)?;
    for (l, &v) in vertices.iter().enumerate() {
        out[v as usize] = row[l];
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    thread_local! {
        /// A proxy of fewer vertices than this fails as if its flows had failed numerically
        /// (`proxy_metric`): the fallback's test.
        pub(super) static FAIL_PROXY_BELOW: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    /// A proxy whose flows fail numerically (injected: `FAIL_PROXY_BELOW`) is retried at
    /// twice the size, then the flows run on the component itself; the warnings say which,
    /// and the metric is the one of the path taken.
    #[test]
    fn a_proxy_that_fails_numerically_falls_back_to_a_finer_one_then_the_component() {
        use crate::eval::ground_truth_shapes::{Sampling, torso};
        let mesh = torso(0.05, Sampling::Uniform).unwrap().mesh;
        let n = mesh.n_vertices();
        let mut params = MetricParams {
            mode: MetricMode::Landmark,
            landmarks: 8,
            flow_vertices: 400,
            ..MetricParams::default()
        };
        params.flow.iterations = 5;
        assert!(n > 1000, "{n}");
        let run = |fail_below: usize| {
            FAIL_PROXY_BELOW.with(|f| f.set(fail_below));
            let m = compute_gcf_metric(&mesh, &params, usize::MAX, &mut Progress::none());
            FAIL_PROXY_BELOW.with(|f| f.set(0));
            m.unwrap()
        };
        let asked = run(0);
        assert!(asked.warnings.is_empty(), "{:?}", asked.warnings);
        let proxy = asked.components[0].flow_vertices;
        assert!(proxy < 600, "{proxy} of {n}");
        let finer = run(proxy + 1);
        let c = &finer.components[0];
        assert!(
            c.flow_vertices > proxy && c.flow_vertices < n,
            "{}",
            c.flow_vertices
        );
        assert_eq!(finer.warnings.len(), 1);
        assert!(
            finer.warnings[0].contains("finer proxy"),
            "{}",
            finer.warnings[0]
        );
        let full = run(usize::MAX);
        assert_eq!(full.components[0].flow_vertices, n);
        assert_eq!(full.warnings.len(), 1);
        assert!(
            full.warnings[0].contains("component itself"),
            "{}",
            full.warnings[0]
        );
        let mut on_mesh = params;
        on_mesh.flow_vertices = usize::MAX;
        let direct = compute_gcf_metric(&mesh, &on_mesh, usize::MAX, &mut Progress::none());
        assert_eq!(full.components[0].rows, direct.unwrap().components[0].rows);
    }

    /// Raw fields r_s(x) = φ(x) + c_s (one function, an offset per source): then
    /// R(x, l) = R(l, x) = |φ(x) − φ(l)| and the estimate must give it exactly, whatever the
    /// weights. With a bump at each source (R no longer symmetric) the block is still exactly
    /// symmetric with a zero diagonal, and the rows are no longer the forward ones.
    #[test]
    fn reverse_estimate_is_exact_for_offset_fields_and_keeps_the_block_symmetric() {
        let n = 40;
        let phi: Vec<f64> = (0..n)
            .map(|i| (i as f64 * 0.3).sin() + 0.05 * i as f64)
            .collect();
        let sources = [3u32, 17, 31, 8];
        let m = sources.len();
        // Graph distances on a path 0 – 1 – … – n−1.
        let distances: Vec<f64> = sources
            .iter()
            .flat_map(|&l| (0..n).map(move |x| (x as f64 - l as f64).abs()))
            .collect();
        let mut rows: Vec<f64> = (0..m * n)
            .map(|k| phi[k % n] + 10.0 * (k / n) as f64)
            .collect();
        reverse_estimate(&mut rows, &sources, &distances, n);
        for a in 0..m {
            for x in 0..n {
                let want = (phi[x] - phi[sources[a] as usize]).abs();
                assert!((rows[a * n + x] - want).abs() < 1e-12, "row {a}, x {x}");
            }
        }
        // A source-dependent bump: the block stays exactly symmetric with a zero diagonal,
        // and off the block the reverse values differ from the forward ones.
        let mut rows: Vec<f64> = (0..m * n)
            .map(|k| {
                let (a, x) = (k / n, k % n);
                let l = sources[a] as f64;
                phi[x] + 2.0 / (1.0 + (x as f64 - l).powi(2))
            })
            .collect();
        let forward: Vec<f64> = {
            let mut r = rows.clone();
            relative_to_sources(&mut r, &sources, n);
            r
        };
        reverse_estimate(&mut rows, &sources, &distances, n);
        for a in 0..m {
            assert_eq!(rows[a * n + sources[a] as usize], 0.0);
            for b in 0..m {
                assert_eq!(
                    rows[a * n + sources[b] as usize],
                    rows[b * n + sources[a] as usize]
                );
            }
        }
        assert!(
            rows.iter().zip(&forward).any(|(r, f)| (r - f).abs() > 1e-3),
            "the reverse estimate changed nothing"
        );
    }

    /// The weights reach the field of the landmark nearest a vertex first: a vertex next to a
    /// landmark gets (almost) that landmark's reverse value.
    #[test]
    fn reverse_estimate_next_to_a_landmark_is_that_landmarks_value() {
        let n = 200;
        let sources = [0u32, 100, 199];
        let m = sources.len();
        let distances: Vec<f64> = sources
            .iter()
            .flat_map(|&l| (0..n).map(move |x| (x as f64 - l as f64).abs()))
            .collect();
        // r_s(x) = |x − s|^0.5 + s: R(l, x) ≠ R(x, l) off the block.
        let field = |s: f64, x: f64| (x - s).abs().sqrt() + 0.01 * s;
        let mut rows: Vec<f64> = (0..m * n)
            .map(|k| field(sources[k / n] as f64, (k % n) as f64))
            .collect();
        reverse_estimate(&mut rows, &sources, &distances, n);
        // x = 101, next to landmark 100: R̂(101, l) ≈ |r_100(l) − r_100(101)|.
        for (b, &l) in sources.iter().enumerate() {
            let forward = (field(l as f64, 101.0) - field(l as f64, l as f64)).abs();
            let reverse = (field(100.0, l as f64) - field(100.0, 101.0)).abs();
            let got = rows[b * n + 101];
            assert!(
                (got - 0.5 * (forward + reverse)).abs() < 1e-6,
                "{got} {forward} {reverse}"
            );
        }
    }
}
