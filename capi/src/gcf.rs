//! The GCF method: parameters, the metric R, segmentation (also homogenised), one evolved
//! distance field, and the spectrum behind the automatic k.

use crate::call::*;
use crate::handle::*;
use crate::progress::*;
use crate::remesh::*;
use crate::status::*;
use gcfseg_core::error::{Error, Result};
use gcfseg_core::gcf::curvature_flow::FlowParams;
use gcfseg_core::gcf::metric::{MetricMode, MetricParams, gcf_distance};
use gcfseg_core::gcf::segmentation::GcfParams;
use gcfseg_core::geometry::geodesic_distance::InitialMetric;
use gcfseg_core::session::Method;

/// Values of `gcfseg_gcf_params.initial_metric`: the distance the flow starts from.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_initial_metric {
    /// Geodesic distance by the heat method (Crane et al.), the default.
    GCFSEG_METRIC_HEAT = 0,
    /// Shortest paths along mesh edges.
    GCFSEG_METRIC_DIJKSTRA = 1,
    /// Straight-line distance in space.
    GCFSEG_METRIC_EUCLIDEAN = 2,
    /// GPS distance: cotangent Laplace eigenfunctions scaled by 1/sqrt(lambda) (paper Fig. 3).
    GCFSEG_METRIC_GPS = 3,
}

/// Values of `gcfseg_gcf_params.mode`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_metric_mode {
    /// Exact for components of at most 1500 vertices, landmarks above.
    GCFSEG_MODE_AUTO = 0,
    /// Every vertex is a source: 8 n^2 bytes per component, refused with `GCFSEG_TOO_LARGE`
    /// over the memory limit.
    GCFSEG_MODE_EXACT = 1,
    /// `landmarks` sources by farthest-point sampling, Nystrom extension of the embedding.
    GCFSEG_MODE_LANDMARK = 2,
}

/// Parameters of the GCF functions. Fill with `gcfseg_gcf_params_default`, then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_gcf_params {
    /// sizeof(gcfseg_gcf_params), set by `gcfseg_gcf_params_default`.
    pub struct_size: usize,
    /// Segments per connected component. Default 0: chosen per component (k-means into 15
    /// clusters, then merged across boundaries that are not concave creases and where a part
    /// does not protrude; `gcfseg_get_gcf_spectrum` reports the count and the eigengap rule's
    /// alternative). More than the mesh allows:
    /// the most it allows, with a warning (see `gcfseg_warning_count`).
    pub k: u32,
    /// A `gcfseg_initial_metric` value. Default `GCFSEG_METRIC_HEAT`.
    pub initial_metric: u32,
    /// A `gcfseg_metric_mode` value. Default `GCFSEG_MODE_AUTO`.
    pub mode: u32,
    /// Landmarks per component in landmark mode; 0: 64.
    pub landmarks: u32,
    /// Flow steps (the paper's 100). Default 100; 0 segments with the initial metric.
    pub iterations: u32,
    /// Worker threads, 0: all cores. Results do not depend on it.
    pub threads: u32,
    /// K, the dimension of the spectral embedding; 0: k.
    pub dims: u32,
    /// k-means runs from different seeds, the best kept; 0: 50.
    pub restarts: u32,
    /// Non-zero: split every segment into edge-connected pieces. Default 0.
    pub split_connected: u32,
    /// Time step as a fraction of the component's surface area (scale and resolution free;
    /// the paper's h on an n-vertex mesh is about time_step * n). Default 0.01.
    pub time_step: f64,
    /// Early stop when a step changes no value by more than tolerance * (range of the initial
    /// distance); 0 runs every step. Default 0.
    pub tolerance: f64,
    /// Strength s of the curvature stopping weight beta = 1/(1 + (s kappa/kappa0)^2) that slows
    /// the flow at creases (the paper's future work); 0 = off, the paper. Default 0.
    pub feature_weight: f64,
    /// sigma of the Gaussian affinity (eq. 3.12) in the mesh's length unit; 0: per component,
    /// 0.5 * the median of the metric over pairs of vertices (in landmark mode each landmark's
    /// row counts for the vertices nearest to it). It is exact mode's width, whose kernel is cut
    /// at 2 sigma; landmark mode's uncut kernel takes the width that gives its landmarks the
    /// same leading spectrum (0.8-0.95 sigma on the meshes measured). Default 0.
    pub sigma: f64,
    /// Seed of the k-means seeding. Same seed, same labels.
    pub seed: u64,
    /// Landmark mode: a component of more vertices runs its flows on an isotropic remesh
    /// with about this many (the landmarks' rows carried back by closest point); 0: 4000;
    /// UINT32_MAX: never. At least 200 otherwise. A caller built against an older header (a
    /// smaller struct_size) gets the default.
    pub flow_vertices: u32,
    /// Non-zero: keep the clustering's cuts as drawn, instead of moving each onto the nearby
    /// path of least cost along concave creases. Default 0 (moved). A caller built against an
    /// older header (a smaller struct_size) gets the default.
    pub raw_boundaries: u32,
}

pub(crate) fn default_gcf_params() -> gcfseg_gcf_params {
    let d = GcfParams::default();
    gcfseg_gcf_params {
        struct_size: std::mem::size_of::<gcfseg_gcf_params>(),
        k: d.k as u32,
        initial_metric: gcfseg_initial_metric::GCFSEG_METRIC_HEAT as u32,
        mode: gcfseg_metric_mode::GCFSEG_MODE_AUTO as u32,
        landmarks: 0,
        iterations: d.metric.flow.iterations,
        threads: 0,
        dims: 0,
        restarts: d.restarts as u32,
        split_connected: 0,
        time_step: d.metric.flow.time_step,
        tolerance: d.metric.flow.tolerance,
        feature_weight: d.metric.flow.feature_weight,
        sigma: d.sigma,
        seed: d.seed,
        flow_vertices: 0,
        raw_boundaries: (!d.refine_boundaries) as u32,
    }
}

/// Fills `*params` with this version's defaults (sizeof of the library's struct). From C and
/// C++ the header's macro of the same name passes the caller's sizeof to the sized function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_params_default(
    params: *mut gcfseg_gcf_params,
) -> gcfseg_status {
    boundary(|| unsafe { write_defaults(params, default_gcf_params()) })
}

/// Fills the first `size` bytes of `*params` (the caller's sizeof) with the defaults and sets
/// `struct_size` to the number of bytes filled.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_params_default_sized(
    params: *mut gcfseg_gcf_params,
    size: usize,
) -> gcfseg_status {
    boundary(|| unsafe {
        write_defaults_sized(params, size, default_gcf_params(), "gcfseg_gcf_params")
    })
}

pub(crate) unsafe fn gcf_params(params: *const gcfseg_gcf_params) -> Result<GcfParams> {
    let p = if params.is_null() {
        default_gcf_params()
    } else {
        unsafe { read_versioned(params, default_gcf_params(), "gcfseg_gcf_params", false) }?
    };
    let initial = match p.initial_metric {
        0 => InitialMetric::Heat,
        1 => InitialMetric::Dijkstra,
        2 => InitialMetric::Euclidean,
        3 => InitialMetric::Gps,
        m => {
            return Err(Error::invalid_argument(format!(
                "initial_metric = {m} is not a gcfseg_initial_metric value"
            )));
        }
    };
    let mode = match p.mode {
        0 => MetricMode::Auto,
        1 => MetricMode::Exact,
        2 => MetricMode::Landmark,
        m => {
            return Err(Error::invalid_argument(format!(
                "mode = {m} is not a gcfseg_metric_mode value"
            )));
        }
    };
    Ok(GcfParams {
        metric: MetricParams {
            initial,
            flow: FlowParams {
                time_step: p.time_step,
                iterations: p.iterations,
                tolerance: p.tolerance,
                feature_weight: p.feature_weight,
            },
            mode,
            landmarks: p.landmarks as usize,
            threads: p.threads as usize,
            flow_vertices: if p.flow_vertices == u32::MAX {
                usize::MAX
            } else {
                p.flow_vertices as usize
            },
        },
        k: p.k as usize,
        sigma: p.sigma,
        dims: p.dims as usize,
        split_connected: p.split_connected != 0,
        restarts: p.restarts as usize,
        seed: p.seed,
        refine_boundaries: p.raw_boundaries == 0,
    })
}

/// Computes the GCF metric R of the mesh (the paper's Sect. 3.2: for each source, the initial
/// distance evolved by the geodesic curvature flow) and keeps it in the handle, for
/// `gcfseg_gcf_segment` and `GCFSEG_WEIGHTS_GCF`. Fields of `params` that do not change the
/// metric (k, sigma, dims, restarts, seed, split_connected, threads) are ignored. NULL
/// params: the defaults. This is the long computation: it reports progress and can be
/// cancelled. On failure the earlier metric is kept.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_compute_gcf_metric(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_gcf_params,
) -> gcfseg_status {
    on_handle(mesh, |guard| {
        let params = unsafe { gcf_params(params) }?;
        params.metric.validate()?;
        let state = &mut *guard;
        with_progress(&state.progress, |p| {
            state.session.ensure_metric(&params.metric, p)?;
            p.report(1.0, "gcf-metric")
        })
    })
}

/// Segments the mesh with the GCF metric (computed first when the handle holds none with
/// these metric parameters): spectral embedding and k-means, k segments per component. The
/// labels replace those of any earlier call; `gcfseg_fiedler_refine` can refine them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_segment(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_gcf_params,
) -> gcfseg_status {
    segmentation_call(mesh, |guard| {
        let params = unsafe { gcf_params(params) }?;
        let state = &mut *guard;
        params.validate(state.session.mesh())?;
        with_progress(&state.progress, |p| {
            state.session.gcf_segment(&params, p).map(|_| ())
        })
    })
}

/// One evolved distance field r(source, .) over the whole mesh (the paper's Fig. 1) into `out`
/// (`len` >= n_vertices), without computing the metric: the raw field, whose level sets are
/// what the flow moves (`iterations` = 0 gives the initial distance). Vertices outside the
/// source's component, and unreferenced ones, get +infinity.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_distance(
    mesh: *const gcfseg_mesh,
    source_vertex: u32,
    params: *const gcfseg_gcf_params,
    out: *mut f64,
    len: usize,
) -> gcfseg_status {
    on_handle(mesh, |guard| {
        let params = unsafe { gcf_params(params) }?;
        let n = guard.session.mesh().n_vertices();
        let out = unsafe { output_slice(out, len, n, "out") }?;
        let field = with_progress(&guard.progress, |p| {
            gcf_distance(
                guard.session.mesh(),
                source_vertex as usize,
                &params.metric,
                guard.session.memory_limit,
                p,
            )
        })?;
        out.copy_from_slice(&field);
        Ok(())
    })
}

/// The GCF segmentation (`gcfseg_gcf_segment`) of the isotropically remeshed mesh (NULL
/// params, NULL remesh: the defaults), with labels for the handle's own vertices and faces by
/// the rule of `gcfseg_fiedler_segment_homogenised` (a face takes the label of the remeshed
/// face nearest its centroid, a vertex that of the remeshed face nearest it, ties to the
/// lowest remeshed face; segments no face receives are dropped, the rest renumbered). The
/// metric is computed on the remeshed mesh and dropped with it: the handle's own GCF metric
/// (from `gcfseg_compute_gcf_metric` or `gcfseg_gcf_segment`) is neither used nor changed, so
/// on a handle without one `GCFSEG_WEIGHTS_GCF` stays `GCFSEG_NOT_READY`. As after
/// `gcfseg_gcf_segment` the Fiedler getters return `GCFSEG_NOT_READY`; labels, count, segment
/// export and `gcfseg_fiedler_refine` work on the result; `gcfseg_gcf_component_count` and
/// `gcfseg_get_gcf_spectrum` describe the remeshed mesh's components (k = 0 counts its parts;
/// a part that reaches no face of the handle's mesh is dropped from the labels).
/// Parameters are checked before the remeshing (k is best effort: more than the remeshed mesh allows gives the most it allows,
/// with a warning). Progress: the remesher's stages, the metric's, embedding and k-means,
/// "transfer labels"; cancelled, the call returns `GCFSEG_CANCELLED` and the earlier results
/// stay.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_segment_homogenised(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_gcf_params,
    remesh: *const gcfseg_remesh_params,
) -> gcfseg_status {
    segmentation_call(mesh, |guard| {
        let params = unsafe { gcf_params(params) }?;
        let remesh = unsafe { remesh_params(remesh) }?;
        let state = &mut *guard;
        let result = with_progress(&state.progress, |p| {
            gcfseg_core::segmentation::homogenised::gcf_segment_homogenised(
                state.session.mesh(),
                &params,
                &remesh,
                state.session.memory_limit,
                p,
            )
        })?;
        let mut seg = result.segmentation;
        seg.components.clear();
        state.session.set_segmentation(seg, Method::Gcf);
        Ok(())
    })
}

/// The evidence behind the k of one component of the last GCF segmentation: the largest
/// eigenvalues of its N = Sigma^-1/2 W Sigma^-1/2 (the GCF paper's Sect. 3.3.3), their gaps
/// and the k the largest gap gives, and, when k was 0, the segments the automatic count left.
/// The automatic count (k = 0) clusters the component into 15 (at most its vertex count), then
/// merges segments across boundaries that are not concave creases and segments that do not
/// protrude (docs/methods.md); it leaves at least 2 on a component of 2 vertices or more.
/// `eigengap_k` is the k in 2 ..= `max_k` with the largest gap `gaps[k - 1]` (the smallest
/// such k on ties), at most the component's vertex count: the spectrum's own suggestion.
/// `gaps[i]` = logit(eigenvalues[i]) - logit(eigenvalues[i + 1]) with logit x = ln(x / (1 - x)),
/// eigenvalues clamped to [`epsilon`, 1 - `epsilon`] and taken as 0 past the last one: the
/// relative gap of N's eigenvalues plus that of the Laplacian's (1 - eigenvalue). Scalars are
/// filled on every call; the arrays where non-NULL, and then need `capacity >= n_eigenvalues`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_gcf_spectrum {
    /// Set by the caller to sizeof(gcfseg_gcf_spectrum).
    pub struct_size: usize,
    /// Out: vertices of the component.
    pub n_vertices: usize,
    /// Out: eigenvalues reported: `max_k` + 1 (fewer on a component of fewer vertices or
    /// landmarks; more when `dims` or k asked for more).
    pub n_eigenvalues: usize,
    /// Out: with k = 0, the segments the automatic count left this component; 0 when the
    /// segmentation was given a k (the count comes from merging an over-segmentation, which a
    /// given k does not run).
    pub automatic_k: usize,
    /// Out: the clusters k-means was asked for on this component (the given k, or 15 when k is
    /// automatic, at most the vertex count); clusters that label no face are merged after.
    pub k: usize,
    /// Out: the eigengap rule's largest k (10).
    pub max_k: usize,
    /// Out: the eigengap rule's clamp of the eigenvalues (0.01).
    pub epsilon: f64,
    /// In: capacity of the two arrays.
    pub capacity: usize,
    /// Out: the eigenvalues, largest first.
    pub eigenvalues: *mut f64,
    /// Out: the gap after each eigenvalue (see above).
    pub gaps: *mut f64,
    /// Out: the k in 2 ..= `max_k` with the largest gap (see above), whatever k was given.
    pub eigengap_k: usize,
}

/// Number of connected components of the last GCF segmentation (each has its own k and
/// `gcfseg_get_gcf_spectrum`), components without area included.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_component_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let out = unsafe { out_ref(out, "out") }?;
        *out = state.session.gcf_segmentation()?.gcf_components.len();
        Ok(())
    })
}

/// Fills `*spectrum` with the eigenvalues, gaps and counts of `component` of the last GCF
/// segmentation (so a person can compare a given k with the spectrum's and the automatic
/// count's). A caller compiled against a header without `eigengap_k` (a smaller
/// struct_size) gets the fields it knows.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_gcf_spectrum(
    mesh: *const gcfseg_mesh,
    component: usize,
    spectrum: *mut gcfseg_gcf_spectrum,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        if spectrum.is_null() {
            return Err(null("spectrum"));
        }
        let c = component_of(
            &state.session.gcf_segmentation()?.gcf_components,
            component,
            "GCF segmentation",
        )?;
        let empty = gcfseg_gcf_spectrum {
            struct_size: std::mem::size_of::<gcfseg_gcf_spectrum>(),
            n_vertices: 0,
            n_eigenvalues: 0,
            automatic_k: 0,
            k: 0,
            max_k: 0,
            epsilon: 0.0,
            capacity: 0,
            eigenvalues: std::ptr::null_mut(),
            gaps: std::ptr::null_mut(),
            eigengap_k: 0,
        };
        let mut p = unsafe { read_versioned(spectrum, empty, "gcfseg_gcf_spectrum", true) }?;
        let n = c.eigenvalues.len();
        p.n_vertices = c.n_vertices;
        p.n_eigenvalues = n;
        p.automatic_k = c.automatic_k;
        p.eigengap_k = c.eigengap_k;
        p.k = c.k;
        p.max_k = gcfseg_core::gcf::automatic_k::AUTO_K_MAX;
        p.epsilon = gcfseg_core::gcf::automatic_k::AUTO_K_EPSILON;
        unsafe { write_versioned(spectrum, p, "gcfseg_gcf_spectrum") }?;
        if !(p.eigenvalues.is_null() && p.gaps.is_null()) {
            check_capacity(n, p.capacity, "spectrum.capacity")?;
        }
        let gaps = gcfseg_core::gcf::automatic_k::eigengaps(&c.eigenvalues);
        unsafe {
            write_optional(p.eigenvalues, n, c.eigenvalues.iter().copied());
            write_optional(p.gaps, n, gaps);
        }
        Ok(())
    })
}
