//! The Fiedler method: parameters, segmentation, divide-and-conquer refinement, the
//! homogenised variant, and the Fiedler vector, profile and peaks behind a segmentation.

use crate::call::*;
use crate::handle::*;
use crate::progress::*;
use crate::remesh::*;
use crate::status::*;
use gcfseg_core::error::{Error, Result};
use gcfseg_core::fiedler::profile::ProfileFilter;
use gcfseg_core::fiedler::segmentation::FiedlerParams;
use gcfseg_core::geometry::laplacian::Weights;
use gcfseg_core::segmentation::homogenised::fiedler_segment_homogenised;
use gcfseg_core::session::Method;

/// Values of `gcfseg_fiedler_params.weights`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_weights {
    /// w_ij = 1 on every edge: the paper's topology-only Laplacian.
    GCFSEG_WEIGHTS_UNIT = 0,
    /// Cotangent weights with lumped (barycentric) mass: the paper's "mixed approach".
    GCFSEG_WEIGHTS_COTANGENT = 1,
    /// The affinity of the GCF metric on mesh edges, exp(-d^2 / 2 sigma_e^2) with d the GCF
    /// distance across the edge and sigma_e its median over the component's edges; unit mass.
    /// Needs `gcfseg_compute_gcf_metric` (or `gcfseg_gcf_segment`) first: `GCFSEG_NOT_READY`.
    GCFSEG_WEIGHTS_GCF = 2,
}

/// Values of `gcfseg_fiedler_params.filter`: how step 6 of the paper low-passes the second
/// differences of the sorted Fiedler vector.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_profile_filter {
    /// The paper as written: moving average of the absolute second differences.
    GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE = 0,
    /// |u'(i+h) - 2u'(i) + u'(i-h)| / h², h = window/2: the signed second differences under a
    /// triangular window. The paper's filter peaks where the sorted vector is steep (the
    /// narrowest isolines, anywhere along a uniform tube); this one peaks where its slope
    /// changes (the two ends of a neck) but is also drawn to the tips of protrusions.
    GCFSEG_FILTER_AVERAGE_THEN_ABSOLUTE = 1,
}

/// Parameters of `gcfseg_fiedler_segment` and `gcfseg_fiedler_refine`. Fill with
/// `gcfseg_fiedler_params_default`, then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_fiedler_params {
    /// sizeof(gcfseg_fiedler_params), set by `gcfseg_fiedler_params_default`.
    pub struct_size: usize,
    /// Segments per connected component (the paper's k). Default 3. 0: chosen per component
    /// (15 bands merged across boundaries that are not concave creases; the count and the
    /// paper's peak rule: `gcfseg_get_fiedler_peaks`). More than
    /// the mesh allows: the most it allows, with a warning (see `gcfseg_warning_count`).
    pub k: u32,
    /// A `gcfseg_weights` value. Default `GCFSEG_WEIGHTS_UNIT`.
    pub weights: u32,
    /// Moving-average window as a fraction of the component's vertex count, in (0, 1);
    /// also the least number of vertices (as a fraction) per band. Default 0.05.
    pub window: f64,
    /// Interactive mode: when `n_thresholds` > 0, cut at these strictly increasing Fiedler
    /// values instead of choosing k - 1 cuts; applied to every component. Default NULL, 0.
    pub thresholds: *const f64,
    pub n_thresholds: usize,
    /// Non-zero: split every segment into edge-connected pieces. Default 0.
    pub split_connected: u32,
    /// A `gcfseg_profile_filter` value. Default `GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE` (the paper).
    pub filter: u32,
    /// Non-zero: keep the bands' cuts as drawn (labels then follow the thresholds exactly),
    /// instead of moving each onto the nearby path of least cost along concave creases, given
    /// thresholds' cuts too. Default 0 (moved). A caller built against an older header (a
    /// smaller struct_size) gets the default.
    pub raw_boundaries: u32,
}

/// The Fiedler profile of one component of the last segmentation (the paper's Fig. 8).
/// Scalars are filled on every call; the arrays are filled where the pointer is non-NULL,
/// and then need `capacity >= n_vertices` (`cut_capacity >= n_cuts`): call once with NULL
/// arrays to learn the sizes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_fiedler_profile {
    /// Set by the caller to sizeof(gcfseg_fiedler_profile).
    pub struct_size: usize,
    /// Out: vertices of the component (length of the arrays below).
    pub n_vertices: usize,
    /// Out: moving-average window, in vertices.
    pub window: usize,
    /// Out: number of cuts (segments of the component minus one).
    pub n_cuts: usize,
    /// Out: λ2 (the Fiedler value, algebraic connectivity) and λ3 (NaN if not computed).
    pub lambda2: f64,
    pub lambda3: f64,
    /// Out: how many computed eigenvalues equal λ2 within a relative 1e-6 (1 = simple).
    pub multiplicity: u32,
    /// In: capacity of the four per-vertex arrays.
    pub capacity: usize,
    /// Out: global vertex ids in increasing Fiedler value (the paper's re-labelling V).
    pub vertices: *mut u32,
    /// Out: the sorted Fiedler values u'_2.
    pub sorted: *mut f64,
    /// Out: absolute second differences d.
    pub second_diff: *mut f64,
    /// Out: filtered second differences d'.
    pub filtered: *mut f64,
    /// In: capacity of the two cut arrays.
    pub cut_capacity: usize,
    /// Out: cut positions (indices into the sorted arrays) and the thresholds there.
    pub cut_positions: *mut u32,
    pub thresholds: *mut f64,
}

/// A profile struct with no buffers, the defaults under a caller's shorter struct.
pub(crate) fn empty_profile() -> gcfseg_fiedler_profile {
    gcfseg_fiedler_profile {
        struct_size: std::mem::size_of::<gcfseg_fiedler_profile>(),
        n_vertices: 0,
        window: 0,
        n_cuts: 0,
        lambda2: f64::NAN,
        lambda3: f64::NAN,
        multiplicity: 0,
        capacity: 0,
        vertices: std::ptr::null_mut(),
        sorted: std::ptr::null_mut(),
        second_diff: std::ptr::null_mut(),
        filtered: std::ptr::null_mut(),
        cut_capacity: 0,
        cut_positions: std::ptr::null_mut(),
        thresholds: std::ptr::null_mut(),
    }
}

pub(crate) fn default_fiedler_params() -> gcfseg_fiedler_params {
    let d = FiedlerParams::default();
    gcfseg_fiedler_params {
        struct_size: std::mem::size_of::<gcfseg_fiedler_params>(),
        k: d.k as u32,
        weights: gcfseg_weights::GCFSEG_WEIGHTS_UNIT as u32,
        window: d.window,
        thresholds: std::ptr::null(),
        n_thresholds: 0,
        split_connected: 0,
        filter: match d.filter {
            ProfileFilter::AbsoluteThenAverage => {
                gcfseg_profile_filter::GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE as u32
            }
            ProfileFilter::AverageThenAbsolute => {
                gcfseg_profile_filter::GCFSEG_FILTER_AVERAGE_THEN_ABSOLUTE as u32
            }
        },
        raw_boundaries: (!d.refine_boundaries) as u32,
    }
}

/// Fills `*params` with this version's defaults, `struct_size` included: it writes
/// sizeof(gcfseg_fiedler_params) of the library. From C and C++ the header's macro of the same
/// name calls `gcfseg_fiedler_params_default_sized` with the caller's sizeof instead, so a
/// caller built against an older (shorter) header is never overrun; bindings that declare the
/// struct themselves (ctypes) should call the sized function too.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_params_default(
    params: *mut gcfseg_fiedler_params,
) -> gcfseg_status {
    boundary(|| unsafe { write_defaults(params, default_fiedler_params()) })
}

/// Fills the first `size` bytes of `*params` (the caller's sizeof) with the defaults and sets
/// `struct_size` to the number of bytes filled: at most this version's struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_params_default_sized(
    params: *mut gcfseg_fiedler_params,
    size: usize,
) -> gcfseg_status {
    boundary(|| unsafe {
        write_defaults_sized(
            params,
            size,
            default_fiedler_params(),
            "gcfseg_fiedler_params",
        )
    })
}

/// `n_vertices`: of the mesh the parameters are for, which bounds `n_thresholds` before the
/// caller's array is read.
pub(crate) unsafe fn fiedler_params(
    params: *const gcfseg_fiedler_params,
    n_vertices: usize,
) -> Result<FiedlerParams> {
    let p = if params.is_null() {
        default_fiedler_params()
    } else {
        unsafe {
            read_versioned(
                params,
                default_fiedler_params(),
                "gcfseg_fiedler_params",
                false,
            )
        }?
    };
    let weights = match p.weights {
        0 => Weights::Unit,
        1 => Weights::Cotangent,
        2 => Weights::Gcf,
        w => {
            return Err(Error::invalid_argument(format!(
                "weights = {w} is not a gcfseg_weights value"
            )));
        }
    };
    if p.n_thresholds >= n_vertices.max(1) {
        return Err(Error::invalid_argument(format!(
            "params.n_thresholds = {}: a mesh of {n_vertices} vertices takes at most {} thresholds (every band needs a vertex)",
            p.n_thresholds,
            n_vertices.saturating_sub(1)
        )));
    }
    let thresholds = if p.n_thresholds > 0 {
        Some(unsafe { input_slice(p.thresholds, p.n_thresholds, "params.thresholds") }?.to_vec())
    } else {
        None
    };
    let filter = match p.filter {
        0 => ProfileFilter::AbsoluteThenAverage,
        1 => ProfileFilter::AverageThenAbsolute,
        f => {
            return Err(Error::invalid_argument(format!(
                "filter = {f} is not a gcfseg_profile_filter value"
            )));
        }
    };
    Ok(FiedlerParams {
        filter,
        k: p.k as usize,
        window: p.window,
        weights,
        thresholds,
        split_connected: p.split_connected != 0,
        refine_boundaries: p.raw_boundaries == 0,
    })
}

/// Segments the mesh by its Fiedler vector (NULL params: the defaults). The labels replace
/// those of any earlier call; on failure the earlier results are kept.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_segment(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_fiedler_params,
) -> gcfseg_status {
    segmentation_call(mesh, |guard| {
        let params = unsafe { fiedler_params(params, guard.session.mesh().n_vertices()) }?;
        let state = &mut *guard;
        with_progress(&state.progress, |p| {
            state.session.fiedler_segment(&params, p).map(|_| ())
        })
    })
}

/// Divide and conquer: cuts segment `segment` of the current segmentation (Fiedler or GCF)
/// into k pieces (or
/// at `params.thresholds`) with the Fiedler vector of that segment's faces alone. Piece 0
/// keeps the id `segment`, the others are appended after the existing ids; all other labels
/// stay. The profile and Fiedler vector getters then describe the refined segment.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_refine(
    mesh: *mut gcfseg_mesh,
    segment: u32,
    params: *const gcfseg_fiedler_params,
) -> gcfseg_status {
    segmentation_call(mesh, |guard| {
        let params = unsafe { fiedler_params(params, guard.session.mesh().n_vertices()) }?;
        let state = &mut *guard;
        if state.session.segmentation().is_err() {
            return Err(Error::not_ready(
                "refining needs a segmentation: call gcfseg_fiedler_segment or gcfseg_gcf_segment first",
            ));
        }
        if params.weights == Weights::Gcf {
            return Err(Error::invalid_argument(
                "refining uses the Fiedler vector of the segment alone: use unit or cotangent weights",
            ));
        }
        with_progress(&state.progress, |p| {
            state
                .session
                .refine(segment as usize, &params, p)
                .map(|_| ())
        })
    })
}

/// Copies the Fiedler value of every vertex (`len` >= n_vertices) from the last segmentation:
/// per component, M-normalised; NaN for vertices it did not cover (unreferenced vertices, and
/// after a refinement every vertex outside the refined segment).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_fiedler_vector(
    mesh: *const gcfseg_mesh,
    out: *mut f64,
    len: usize,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let seg = state.session.fiedler_segmentation()?;
        unsafe { output_slice(out, len, seg.fiedler.len(), "fiedler vector") }?
            .copy_from_slice(&seg.fiedler);
        Ok(())
    })
}

/// Number of connected components the last segmentation (or refinement) worked on: the
/// valid `component` arguments of `gcfseg_get_fiedler_profile`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_component_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let out = unsafe { out_ref(out, "out") }?;
        *out = state.session.fiedler_segmentation()?.components.len();
        Ok(())
    })
}

/// Fills `*profile` with the Fiedler profile of `component` of the last segmentation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_fiedler_profile(
    mesh: *const gcfseg_mesh,
    component: usize,
    profile: *mut gcfseg_fiedler_profile,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        if profile.is_null() {
            return Err(null("profile"));
        }
        let c = component_of(
            &state.session.fiedler_segmentation()?.components,
            component,
            "segmentation",
        )?;
        let mut p =
            unsafe { read_versioned(profile, empty_profile(), "gcfseg_fiedler_profile", true) }?;
        let n = c.profile.sorted.len();
        let n_cuts = c.cuts.positions.len();
        p.n_vertices = n;
        p.window = c.profile.window;
        p.n_cuts = n_cuts;
        p.lambda2 = c.spectrum.eigenvalues.first().copied().unwrap_or(f64::NAN);
        p.lambda3 = c.spectrum.eigenvalues.get(1).copied().unwrap_or(f64::NAN);
        p.multiplicity = c.spectrum.multiplicity as u32;
        unsafe { write_versioned(profile, p, "gcfseg_fiedler_profile") }?;
        let per_vertex = !(p.vertices.is_null()
            && p.sorted.is_null()
            && p.second_diff.is_null()
            && p.filtered.is_null());
        if per_vertex {
            check_capacity(n, p.capacity, "profile.capacity")?;
        }
        let per_cut = !(p.cut_positions.is_null() && p.thresholds.is_null());
        if per_cut {
            check_capacity(n_cuts, p.cut_capacity, "profile.cut_capacity")?;
        }
        let vertices = c.profile.order.iter();
        unsafe {
            write_optional(
                p.vertices,
                n,
                vertices.map(|&l| c.spectrum.vertices[l as usize]),
            );
            write_optional(p.sorted, n, c.profile.sorted.iter().copied());
            write_optional(p.second_diff, n, c.profile.second_diff.iter().copied());
            write_optional(p.filtered, n, c.profile.filtered.iter().copied());
            write_optional(
                p.cut_positions,
                n_cuts,
                c.cuts.positions.iter().map(|&x| x as u32),
            );
            write_optional(p.thresholds, n_cuts, c.cuts.thresholds.iter().copied());
        }
        Ok(())
    })
}

/// The Fiedler segmentation of the isotropically remeshed mesh (NULL params: the defaults),
/// with labels for the handle's own vertices and faces: a face takes the label of the
/// remeshed face nearest its centroid, a vertex that of the remeshed face nearest it (ties:
/// the lowest remeshed face); segments no face receives are dropped and the rest renumbered.
/// `gcfseg_get_fiedler_vector` then gives the remeshed Fiedler vector interpolated at each
/// vertex; the profile belongs to the remeshed mesh and is not kept
/// (`gcfseg_fiedler_component_count` gives 0). `params.weights` must be unit or cotangent.
/// Progress: the remesher's stages (as in `gcfseg_isotropic_remesh`), the segmentation's, then
/// "transfer labels"; cancelled, the call returns `GCFSEG_CANCELLED` and the earlier results
/// stay.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_segment_homogenised(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_fiedler_params,
    remesh: *const gcfseg_remesh_params,
) -> gcfseg_status {
    segmentation_call(mesh, |guard| {
        let params = unsafe { fiedler_params(params, guard.session.mesh().n_vertices()) }?;
        let remesh = unsafe { remesh_params(remesh) }?;
        if params.weights == Weights::Gcf {
            return Err(Error::invalid_argument(
                "the homogenised segmentation computes its own mesh: use unit or cotangent weights",
            ));
        }
        let state = &mut *guard;
        let result = with_progress(&state.progress, |p| {
            fiedler_segment_homogenised(
                state.session.mesh(),
                &params,
                &remesh,
                state.session.memory_limit,
                p,
            )
        })?;
        let mut seg = result.segmentation;
        seg.components.clear();
        state.session.set_segmentation(seg, Method::Fiedler);
        Ok(())
    })
}

/// The evidence behind one component's count: the segments the automatic count (k = 0) left
/// it, and the candidate cuts of its Fiedler profile: every local maximum of the filtered
/// differences that the cuts may take, ranked as they take them (by decreasing topographic
/// prominence, each at least a window from those before it; the first k - 1 are the cuts for
/// k segments). The automatic count cuts the profile into 15 bands, moves the cuts onto
/// concave creases, then merges neighbouring bands across boundaries that are not creases
/// and bands that do not protrude (docs/methods.md). The paper's peak rule, `peak_rule_k`,
/// cuts at the peaks before the largest ratio prominences[i] / prominences[i + 1] among the
/// peaks of prominence >= `floor_ratio * level`, when that ratio is >= `gap_ratio` (else at
/// none).
/// Scalars are filled on every call; the arrays where non-NULL, and then need
/// `capacity >= n_peaks`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_fiedler_peaks {
    /// Set by the caller to sizeof(gcfseg_fiedler_peaks).
    pub struct_size: usize,
    /// Out: number of candidate peaks.
    pub n_peaks: usize,
    /// Out: the scale of the prominences, the mean of the filtered differences a window in
    /// from each end of the profile.
    pub level: f64,
    /// Out: the rule's floor (1): only peaks of prominence >= floor_ratio * level count.
    pub floor_ratio: f64,
    /// Out: the rule's least gap (2) between the last neck's prominence and the next one's.
    pub gap_ratio: f64,
    /// Out: with k = 0, the segments the automatic count left this component; 0 when the
    /// segmentation was given a k or thresholds (the count comes from merging an
    /// over-segmentation, which they do not run).
    pub automatic_k: usize,
    /// In: capacity of the two arrays.
    pub capacity: usize,
    /// Out: peak positions (indices into the sorted profile arrays), in ranked order.
    pub positions: *mut u32,
    /// Out: their prominences, in the unit of the filtered differences (non-increasing).
    pub prominences: *mut f64,
    /// Out: the peak rule's count, 1 + the necks it picks (above), whatever k was given.
    pub peak_rule_k: usize,
}

/// Fills `*peaks` with the counts and ranked candidate cuts of `component` of the last
/// Fiedler segmentation, whatever its k (so a person can compare a given k with the automatic
/// one). A caller compiled against a header without `peak_rule_k` (a smaller struct_size)
/// gets the fields it knows.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_fiedler_peaks(
    mesh: *const gcfseg_mesh,
    component: usize,
    peaks: *mut gcfseg_fiedler_peaks,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        if peaks.is_null() {
            return Err(null("peaks"));
        }
        let c = component_of(
            &state.session.fiedler_segmentation()?.components,
            component,
            "segmentation",
        )?;
        let empty = gcfseg_fiedler_peaks {
            struct_size: std::mem::size_of::<gcfseg_fiedler_peaks>(),
            n_peaks: 0,
            level: 0.0,
            floor_ratio: 0.0,
            gap_ratio: 0.0,
            automatic_k: 0,
            capacity: 0,
            positions: std::ptr::null_mut(),
            prominences: std::ptr::null_mut(),
            peak_rule_k: 0,
        };
        let mut p = unsafe { read_versioned(peaks, empty, "gcfseg_fiedler_peaks", true) }?;
        let n = c.peaks.len();
        p.n_peaks = n;
        p.level = c.peak_level;
        p.floor_ratio = gcfseg_core::fiedler::profile::PEAK_FLOOR;
        p.gap_ratio = gcfseg_core::fiedler::profile::NECK_GAP;
        p.automatic_k = c.automatic_k;
        p.peak_rule_k = c.peak_rule_k();
        unsafe { write_versioned(peaks, p, "gcfseg_fiedler_peaks") }?;
        if !(p.positions.is_null() && p.prominences.is_null()) {
            check_capacity(n, p.capacity, "peaks.capacity")?;
        }
        unsafe {
            write_optional(p.positions, n, c.peaks.iter().map(|k| k.position as u32));
            write_optional(p.prominences, n, c.peaks.iter().map(|k| k.prominence));
        }
        Ok(())
    })
}
