//! The C boundary, and the only place that touches raw pointers: it checks and converts the
//! caller's arguments, calls the core, and turns every outcome — including a panic — into a
//! `gcfseg_status` plus a thread-local message. Nothing here computes.
#![allow(non_camel_case_types)]
#![allow(clippy::missing_safety_doc)]

use crate::curvature_flow::FlowParams;
use crate::error::{Error, ErrorKind, Result};
use crate::fiedler_profile::ProfileFilter;
use crate::fiedler_segmentation::{
    FiedlerParams, Segmentation, SpectrumCache, fiedler_segment, refine_segment,
};
use crate::gcf_metric::{GcfMetric, MetricMode, MetricParams, compute_gcf_metric, gcf_distance};
use crate::gcf_segmentation::{GcfParams, gcf_laplacian, gcf_segment};
use crate::geodesic_distance::InitialMetric;
use crate::laplacian::Weights;
use crate::mesh::{Mesh, MeshInfo};
use crate::progress::Progress;
use glam::DVec3;
use std::cell::RefCell;
use std::ffi::{CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard, TryLockError};

/// Major version of the library (semantic versioning), equal to Cargo.toml's.
pub const GCFSEG_VERSION_MAJOR: u32 = 0;
/// Minor version of the library.
pub const GCFSEG_VERSION_MINOR: u32 = 1;
/// Patch version of the library.
pub const GCFSEG_VERSION_PATCH: u32 = 0;
/// Version of the binary interface: bumped only when an existing function or struct layout
/// changes incompatibly. Compare `gcfseg_abi_version()` with this macro at start-up.
pub const GCFSEG_ABI_VERSION: u32 = 1;
/// Label of vertices that belong to no segment (unreferenced vertices).
pub const GCFSEG_NO_LABEL: u32 = u32::MAX;
/// Memory limit of a new handle: 4 GiB.
pub const GCFSEG_DEFAULT_MEMORY_LIMIT: u64 = 4_294_967_296;

const fn parse_u32(s: &str) -> u32 {
    let b = s.as_bytes();
    let mut i = 0;
    let mut v = 0u32;
    while i < b.len() {
        v = v * 10 + (b[i] - b'0') as u32;
        i += 1;
    }
    v
}
const _: () = assert!(GCFSEG_VERSION_MAJOR == parse_u32(env!("CARGO_PKG_VERSION_MAJOR")));
const _: () = assert!(GCFSEG_VERSION_MINOR == parse_u32(env!("CARGO_PKG_VERSION_MINOR")));
const _: () = assert!(GCFSEG_VERSION_PATCH == parse_u32(env!("CARGO_PKG_VERSION_PATCH")));

/// Result of every fallible function. `GCFSEG_OK` is 0; the others name one kind of failure,
/// and `gcfseg_last_error_message` says which element or argument caused it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_status {
    GCFSEG_OK = 0,
    /// A required pointer argument was NULL.
    GCFSEG_NULL_POINTER = 1,
    /// The mesh arrays are unusable: empty, non-finite coordinate, index out of range.
    GCFSEG_INVALID_MESH = 2,
    /// A parameter is out of its documented range.
    GCFSEG_INVALID_ARGUMENT = 3,
    /// Results were asked for before they were computed.
    GCFSEG_NOT_READY = 4,
    /// An output buffer is shorter than the result; the message gives the needed length.
    GCFSEG_BUFFER_TOO_SMALL = 5,
    /// The computation would need more memory than the handle's limit (or than is available).
    GCFSEG_TOO_LARGE = 6,
    /// A solver failed to converge or met a non-positive-definite matrix.
    GCFSEG_NUMERICAL_FAILURE = 7,
    /// The progress callback returned false; the handle stays usable.
    GCFSEG_CANCELLED = 8,
    /// Another call on the same handle is running: from another thread, or the call whose
    /// progress callback is making this one.
    GCFSEG_BUSY = 9,
    /// A bug in gcfseg (a caught panic); please report it with the message.
    GCFSEG_INTERNAL_ERROR = 10,
}
use gcfseg_status::*;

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

/// Which elements `gcfseg_get_labels` returns labels for.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum gcfseg_element {
    GCFSEG_VERTEX = 1,
    GCFSEG_FACE = 2,
}

/// Called during long work with the fraction done (0..1) and the stage's name. Return true
/// to continue, false to cancel: the running call then returns `GCFSEG_CANCELLED` after at
/// most one more linear solve. It is called on the thread that made the call, and must not
/// throw or unwind.
pub type gcfseg_progress_fn = Option<
    unsafe extern "C" fn(user_data: *mut c_void, fraction: f32, stage: *const c_char) -> bool,
>;

/// What a mesh is made of, as counted when the handle was created.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct gcfseg_mesh_stats {
    /// Set by the caller to sizeof(gcfseg_mesh_stats); only that many bytes are written.
    pub struct_size: usize,
    pub n_vertices: usize,
    pub n_faces: usize,
    /// Unique undirected edges (edges of repeated-index faces excluded).
    pub n_edges: usize,
    /// Connected components of the referenced vertices.
    pub n_components: usize,
    /// Edges with exactly one incident face. Here and below, faces with a repeated index have
    /// no edges and are in no fan: a face (i, i, j) on a boundary edge leaves it a boundary.
    pub n_boundary_edges: usize,
    /// Edges with three or more incident faces.
    pub n_nonmanifold_edges: usize,
    /// Vertices whose incident faces form more than one fan.
    pub n_nonmanifold_vertices: usize,
    /// Faces with a repeated index or (numerically) zero area: twice the area at most 1e-12
    /// times the longest edge squared, compared on the face's own scale, so that the count is
    /// the same at any scale (1e300 and 1e-300 alike).
    pub n_degenerate_faces: usize,
    /// Faces with the same vertex set as an earlier face.
    pub n_duplicate_faces: usize,
    /// Vertices no face references; they get `GCFSEG_NO_LABEL`.
    pub n_unreferenced_vertices: usize,
    /// Computed without spurious overflow or underflow: +inf or 0 only when the area itself
    /// is not representable.
    pub surface_area: f64,
    /// Diagonal of the bounding box of the referenced vertices, computed without spurious
    /// overflow or underflow (proportional to the scale from 1e-300 to 1e300).
    pub bbox_diagonal: f64,
}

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
    /// Segments per connected component. Default 4. 0: chosen per component from the eigengap
    /// of its spectral embedding (see `gcfseg_get_gcf_spectrum`). More than the mesh allows:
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
}

/// Parameters of `gcfseg_fiedler_segment` and `gcfseg_fiedler_refine`. Fill with
/// `gcfseg_fiedler_params_default`, then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_fiedler_params {
    /// sizeof(gcfseg_fiedler_params), set by `gcfseg_fiedler_params_default`.
    pub struct_size: usize,
    /// Segments per connected component (the paper's k). Default 3. 0: chosen per component
    /// from the prominences of its profile's peaks (see `gcfseg_get_fiedler_peaks`). More than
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
fn empty_profile() -> gcfseg_fiedler_profile {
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

/// An opaque mesh handle: a copy of the caller's mesh plus the results computed on it.
pub struct gcfseg_mesh {
    state: Mutex<HandleState>,
}

struct ProgressHook {
    callback: gcfseg_progress_fn,
    user_data: *mut c_void,
}

struct HandleState {
    mesh: Mesh,
    memory_limit: usize,
    progress: ProgressHook,
    cache: SpectrumCache,
    segmentation: Option<Segmentation>,
    /// The GCF metric of the last `gcfseg_compute_gcf_metric` / `gcfseg_gcf_segment`.
    gcf_metric: Option<GcfMetric>,
    /// Which method made `segmentation` (the Fiedler getters need a Fiedler segmentation).
    segmented_by_gcf: bool,
    /// The warnings of the last segmentation call (`gcfseg_warning_count`).
    warnings: Vec<String>,
}

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

fn set_last_error(message: &str) {
    LAST_ERROR.with(|e| {
        let mut e = e.borrow_mut();
        e.clear();
        e.push_str(message);
    });
}

fn status_of(kind: ErrorKind) -> gcfseg_status {
    match kind {
        ErrorKind::NullPointer => GCFSEG_NULL_POINTER,
        ErrorKind::InvalidMesh => GCFSEG_INVALID_MESH,
        ErrorKind::InvalidArgument => GCFSEG_INVALID_ARGUMENT,
        ErrorKind::NotReady => GCFSEG_NOT_READY,
        ErrorKind::BufferTooSmall => GCFSEG_BUFFER_TOO_SMALL,
        ErrorKind::TooLarge => GCFSEG_TOO_LARGE,
        ErrorKind::NumericalFailure => GCFSEG_NUMERICAL_FAILURE,
        ErrorKind::Cancelled => GCFSEG_CANCELLED,
        ErrorKind::Busy => GCFSEG_BUSY,
        ErrorKind::Internal => GCFSEG_INTERNAL_ERROR,
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The panic boundary around every exported function: a panic becomes
/// `GCFSEG_INTERNAL_ERROR`, an error its status; the message goes to the thread-local slot.
fn boundary(work: impl FnOnce() -> Result<()>) -> gcfseg_status {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(Ok(())) => {
            set_last_error("");
            GCFSEG_OK
        }
        Ok(Err(e)) => {
            set_last_error(&e.message);
            status_of(e.kind)
        }
        Err(payload) => {
            set_last_error(&format!(
                "internal error (a bug in gcfseg): {}",
                panic_message(&*payload)
            ));
            GCFSEG_INTERNAL_ERROR
        }
    }
}

fn null(name: &str) -> Error {
    Error::new(ErrorKind::NullPointer, format!("{name} is NULL"))
}

/// A slice from the caller: NULL is allowed only for a zero length.
unsafe fn input_slice<'a, T>(p: *const T, len: usize, name: &str) -> Result<&'a [T]> {
    if len == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Error::new(
            ErrorKind::NullPointer,
            format!("{name} is NULL but its length is {len}"),
        ));
    }
    if len
        .checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(Error::invalid_argument(format!(
            "{name}: length {len} overflows the address space"
        )));
    }
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

fn check_capacity(needed: usize, len: usize, what: &str) -> Result<()> {
    if len < needed {
        Err(Error::new(
            ErrorKind::BufferTooSmall,
            format!("{what} needs {needed} entries but the buffer holds {len}"),
        ))
    } else {
        Ok(())
    }
}

unsafe fn output_slice<'a, T>(
    p: *mut T,
    len: usize,
    needed: usize,
    name: &str,
) -> Result<&'a mut [T]> {
    if p.is_null() {
        return Err(null(name));
    }
    check_capacity(needed, len, name)?;
    Ok(unsafe { std::slice::from_raw_parts_mut(p, needed) })
}

/// Locks a handle for one call; a second concurrent call gets `GCFSEG_BUSY`. A handle whose
/// previous call panicked loses its results (they may be half-written) but stays usable.
fn lock(mesh: *const gcfseg_mesh) -> Result<MutexGuard<'static, HandleState>> {
    let handle: &'static gcfseg_mesh = unsafe { mesh.as_ref() }.ok_or_else(|| null("mesh"))?;
    match handle.state.try_lock() {
        Ok(g) => Ok(g),
        Err(TryLockError::WouldBlock) => Err(Error::new(
            ErrorKind::Busy,
            "another call is running on this mesh handle",
        )),
        Err(TryLockError::Poisoned(p)) => {
            handle.state.clear_poison();
            let mut g = p.into_inner();
            g.cache = SpectrumCache::default();
            g.segmentation = None;
            g.gcf_metric = None;
            g.warnings.clear();
            Ok(g)
        }
    }
}

/// Reads a versioned struct: `struct_size` bytes of the caller's struct over the defaults, so
/// that a caller built against an older header (a shorter struct) still works. A larger struct
/// (a newer header) is refused for parameters — their unknown fields would be ignored silently
/// — and accepted for output structs, of which only the known part is written.
unsafe fn read_versioned<T: Copy>(
    p: *const T,
    defaults: T,
    name: &str,
    allow_larger: bool,
) -> Result<T> {
    let size = unsafe { *(p as *const usize) };
    let full = std::mem::size_of::<T>();
    let larger = size > full && !allow_larger;
    if size < std::mem::size_of::<usize>() || larger {
        return Err(Error::invalid_argument(format!(
            "{name}.struct_size is {size}; this version of gcfseg expects at most {full}: fill the struct with its _default function"
        )));
    }
    let mut out = defaults;
    unsafe {
        std::ptr::copy_nonoverlapping(
            p as *const u8,
            &mut out as *mut T as *mut u8,
            size.min(full),
        )
    };
    Ok(out)
}

/// Writes the first `min(struct_size, sizeof)` bytes of `value` into the caller's struct and
/// sets its `struct_size` to the number of bytes written.
unsafe fn write_versioned<T: Copy>(p: *mut T, value: T, name: &str) -> Result<()> {
    let size = unsafe { *(p as *const usize) };
    let full = std::mem::size_of::<T>();
    if size < std::mem::size_of::<usize>() {
        return Err(Error::invalid_argument(format!(
            "{name}.struct_size is {size}: set it to sizeof({name})"
        )));
    }
    let n = size.min(full);
    unsafe {
        std::ptr::copy_nonoverlapping(&value as *const T as *const u8, p as *mut u8, n);
        *(p as *mut usize) = n;
    }
    Ok(())
}

/// The body of every `*_params_default_sized`: writes the first `size` bytes (the caller's
/// sizeof) of `defaults` and sets `struct_size` to the number of bytes written.
unsafe fn write_defaults_sized<T: Copy>(
    p: *mut T,
    size: usize,
    defaults: T,
    name: &str,
) -> Result<()> {
    if p.is_null() {
        return Err(null("params"));
    }
    if size < std::mem::size_of::<usize>() {
        return Err(Error::invalid_argument(format!(
            "size = {size}: pass sizeof({name})"
        )));
    }
    unsafe {
        *(p as *mut usize) = size;
        write_versioned(p, defaults, name)
    }
}

/// The library's version, "MAJOR.MINOR.PATCH", a static string.
#[unsafe(no_mangle)]
pub extern "C" fn gcfseg_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr() as *const c_char
}

/// The ABI version the library was built with; equal to `GCFSEG_ABI_VERSION` when the header
/// and the library match.
#[unsafe(no_mangle)]
pub extern "C" fn gcfseg_abi_version() -> u32 {
    GCFSEG_ABI_VERSION
}

/// A static English name for a status code ("unknown status" for values not in the enum).
#[unsafe(no_mangle)]
pub extern "C" fn gcfseg_status_str(status: c_int) -> *const c_char {
    let s: &'static str = match status {
        0 => "ok\0",
        1 => "null pointer\0",
        2 => "invalid mesh\0",
        3 => "invalid argument\0",
        4 => "not ready: results asked for before they were computed\0",
        5 => "buffer too small\0",
        6 => "too large for the memory limit\0",
        7 => "numerical failure\0",
        8 => "cancelled\0",
        9 => "busy: another call is running on this handle\0",
        10 => "internal error\0",
        _ => "unknown status\0",
    };
    s.as_ptr() as *const c_char
}

/// Copies the message of the last failed call on this thread (empty after a success) into
/// `buf` (NUL-terminated, truncated to `len - 1` bytes; `buf` may be NULL when `len` is 0).
/// Returns the message's full length in bytes, without the NUL, like snprintf.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_last_error_message(buf: *mut c_char, len: usize) -> usize {
    catch_unwind(|| {
        LAST_ERROR.with(|e| {
            let e = e.borrow();
            if !buf.is_null() && len > 0 {
                let n = e.len().min(len - 1);
                unsafe {
                    std::ptr::copy_nonoverlapping(e.as_ptr(), buf as *mut u8, n);
                    *buf.add(n) = 0;
                }
            }
            e.len()
        })
    })
    .unwrap_or(0)
}

fn new_handle(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<*mut gcfseg_mesh> {
    let mesh = Mesh::new(positions, triangles)?;
    let state = HandleState {
        mesh,
        memory_limit: usize::try_from(GCFSEG_DEFAULT_MEMORY_LIMIT).unwrap_or(usize::MAX),
        progress: ProgressHook {
            callback: None,
            user_data: std::ptr::null_mut(),
        },
        cache: SpectrumCache::default(),
        segmentation: None,
        gcf_metric: None,
        segmented_by_gcf: false,
        warnings: Vec::new(),
    };
    Ok(Box::into_raw(Box::new(gcfseg_mesh {
        state: Mutex::new(state),
    })))
}

unsafe fn mesh_new_impl<F: Copy + Into<f64>>(
    positions: *const F,
    n_vertices: usize,
    triangles: *const u32,
    n_triangles: usize,
    out: *mut *mut gcfseg_mesh,
) -> Result<()> {
    if out.is_null() {
        return Err(null("out"));
    }
    unsafe { *out = std::ptr::null_mut() };
    let n_coords = n_vertices.checked_mul(3).ok_or_else(|| {
        Error::invalid_argument(format!(
            "n_vertices = {n_vertices}: 3 * n_vertices overflows"
        ))
    })?;
    let n_indices = n_triangles.checked_mul(3).ok_or_else(|| {
        Error::invalid_argument(format!(
            "n_triangles = {n_triangles}: 3 * n_triangles overflows"
        ))
    })?;
    // Refused before a single coordinate is read or copied: byte sizes that overflow (like
    // input_slice, which comes later), then counts beyond 32-bit indices and corner ids.
    for (len, size, name) in [
        (n_coords, std::mem::size_of::<F>(), "positions"),
        (n_indices, std::mem::size_of::<u32>(), "triangles"),
    ] {
        if len
            .checked_mul(size)
            .is_none_or(|b| b > isize::MAX as usize)
        {
            return Err(Error::invalid_argument(format!(
                "{name}: length {len} overflows the address space"
            )));
        }
    }
    if n_vertices >= GCFSEG_NO_LABEL as usize {
        return Err(Error::too_large(format!(
            "n_vertices = {n_vertices}: at most {} vertices are supported (indices are 32-bit)",
            GCFSEG_NO_LABEL - 1
        )));
    }
    if n_indices > u32::MAX as usize {
        return Err(Error::too_large(format!(
            "n_triangles = {n_triangles}: at most {} triangles are supported (corner ids are 32-bit)",
            u32::MAX / 3
        )));
    }
    let coords = unsafe { input_slice(positions, n_coords, "positions") }?;
    let indices = unsafe { input_slice(triangles, n_indices, "triangles") }?;
    let mut p = Vec::new();
    p.try_reserve_exact(n_vertices)
        .map_err(|_| Error::too_large("cannot allocate the vertex copy"))?;
    p.extend(
        coords
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0].into(), c[1].into(), c[2].into())),
    );
    let mut t = Vec::new();
    t.try_reserve_exact(n_triangles)
        .map_err(|_| Error::too_large("cannot allocate the triangle copy"))?;
    t.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
    let handle = new_handle(p, t)?;
    unsafe { *out = handle };
    Ok(())
}

/// Creates a handle from `n_vertices` xyz triples (doubles) and `n_triangles` index triples.
/// The arrays are copied and never kept. On failure `*out` is set to NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_new(
    positions: *const f64,
    n_vertices: usize,
    triangles: *const u32,
    n_triangles: usize,
    out: *mut *mut gcfseg_mesh,
) -> gcfseg_status {
    boundary(|| unsafe { mesh_new_impl(positions, n_vertices, triangles, n_triangles, out) })
}

/// As `gcfseg_mesh_new`, with float coordinates (MeshLab's storage).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_new_float(
    positions: *const f32,
    n_vertices: usize,
    triangles: *const u32,
    n_triangles: usize,
    out: *mut *mut gcfseg_mesh,
) -> gcfseg_status {
    boundary(|| unsafe { mesh_new_impl(positions, n_vertices, triangles, n_triangles, out) })
}

/// Frees a handle; NULL is ignored. The handle must not be in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_free(mesh: *mut gcfseg_mesh) {
    if !mesh.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(mesh) })));
    }
}

/// Fills `*out` (whose `struct_size` the caller sets) with counts of the mesh's elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_info(
    mesh: *const gcfseg_mesh,
    out: *mut gcfseg_mesh_stats,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        let i: MeshInfo = state.mesh.topology.info;
        let info = gcfseg_mesh_stats {
            struct_size: std::mem::size_of::<gcfseg_mesh_stats>(),
            n_vertices: i.n_vertices,
            n_faces: i.n_faces,
            n_edges: i.n_edges,
            n_components: i.n_components,
            n_boundary_edges: i.n_boundary_edges,
            n_nonmanifold_edges: i.n_nonmanifold_edges,
            n_nonmanifold_vertices: i.n_nonmanifold_vertices,
            n_degenerate_faces: i.n_degenerate_faces,
            n_duplicate_faces: i.n_duplicate_faces,
            n_unreferenced_vertices: i.n_unreferenced_vertices,
            surface_area: i.surface_area,
            bbox_diagonal: i.bbox_diagonal,
        };
        unsafe { write_versioned(out, info, "gcfseg_mesh_stats") }
    })
}

/// Sets (or, with NULL, removes) the progress callback used by later calls on this handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_set_progress(
    mesh: *mut gcfseg_mesh,
    callback: gcfseg_progress_fn,
    user_data: *mut c_void,
) -> gcfseg_status {
    boundary(|| {
        let mut state = lock(mesh)?;
        state.progress = ProgressHook {
            callback,
            user_data,
        };
        Ok(())
    })
}

/// Bounds the memory of one computation on this handle (factor, bases, dense matrices), in
/// bytes; work that would need more fails with `GCFSEG_TOO_LARGE`. 0 restores the default
/// (`GCFSEG_DEFAULT_MEMORY_LIMIT`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_set_memory_limit(
    mesh: *mut gcfseg_mesh,
    bytes: u64,
) -> gcfseg_status {
    boundary(|| {
        let mut state = lock(mesh)?;
        let bytes = if bytes == 0 {
            GCFSEG_DEFAULT_MEMORY_LIMIT
        } else {
            bytes
        };
        state.memory_limit = usize::try_from(bytes).unwrap_or(usize::MAX);
        Ok(())
    })
}

fn default_fiedler_params() -> gcfseg_fiedler_params {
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
    boundary(|| {
        if params.is_null() {
            return Err(null("params"));
        }
        unsafe { params.write(default_fiedler_params()) };
        Ok(())
    })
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
unsafe fn fiedler_params(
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
    })
}

/// Runs `work` with the handle's progress callback wired in.
fn with_progress<T>(
    hook: &ProgressHook,
    work: impl FnOnce(&mut Progress) -> Result<T>,
) -> Result<T> {
    match hook.callback {
        None => work(&mut Progress::none()),
        Some(cb) => {
            let user_data = hook.user_data;
            let mut call = |fraction: f32, stage: &str| {
                let stage = CString::new(stage).unwrap_or_default();
                unsafe { cb(user_data, fraction, stage.as_ptr()) }
            };
            work(&mut Progress::new(&mut call))
        }
    }
}

/// Segments the mesh by its Fiedler vector (NULL params: the defaults). The labels replace
/// those of any earlier call; on failure the earlier results are kept.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_fiedler_segment(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_fiedler_params,
) -> gcfseg_status {
    boundary(|| {
        let mut guard = lock(mesh)?;
        guard.warnings.clear();
        let params = unsafe { fiedler_params(params, guard.mesh.n_vertices()) }?;
        let state = &mut *guard;
        let seg = with_progress(&state.progress, |p| {
            fiedler_segment(
                &state.mesh,
                &params,
                &mut state.cache,
                state.memory_limit,
                p,
            )
        })?;
        state.warnings = seg.warnings.clone();
        state.segmentation = Some(seg);
        state.segmented_by_gcf = false;
        Ok(())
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
    boundary(|| {
        let mut guard = lock(mesh)?;
        guard.warnings.clear();
        let params = unsafe { fiedler_params(params, guard.mesh.n_vertices()) }?;
        let state = &mut *guard;
        let current = state.segmentation.as_ref().ok_or_else(|| {
            Error::not_ready("refining needs a segmentation: call gcfseg_fiedler_segment or gcfseg_gcf_segment first")
        })?;
        if params.weights == Weights::Gcf {
            return Err(Error::invalid_argument(
                "refining uses the Fiedler vector of the segment alone: use unit or cotangent weights",
            ));
        }
        let seg = with_progress(&state.progress, |p| {
            refine_segment(
                &state.mesh,
                current,
                segment as usize,
                &params,
                state.memory_limit,
                p,
            )
        })?;
        state.warnings = seg.warnings.clone();
        state.segmentation = Some(seg);
        state.segmented_by_gcf = false;
        Ok(())
    })
}

fn segmentation(state: &HandleState) -> Result<&Segmentation> {
    state.segmentation.as_ref().ok_or_else(|| {
        Error::not_ready(
            "no segmentation yet: call gcfseg_fiedler_segment or gcfseg_gcf_segment first",
        )
    })
}

/// The last segmentation, when the Fiedler getters apply to it.
fn fiedler_segmentation(state: &HandleState) -> Result<&Segmentation> {
    let seg = segmentation(state)?;
    if state.segmented_by_gcf {
        return Err(Error::not_ready(
            "the last segmentation was made by gcfseg_gcf_segment, which has no Fiedler vector or profile: call gcfseg_fiedler_segment",
        ));
    }
    Ok(seg)
}

/// Number of segments of the last segmentation; labels run from 0 to count - 1.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_segment_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        unsafe { *out = segmentation(&state)?.count };
        Ok(())
    })
}

/// Copies the labels of every vertex (`GCFSEG_VERTEX`, `len` >= n_vertices) or face
/// (`GCFSEG_FACE`, `len` >= n_faces) into `out`. Unreferenced vertices get `GCFSEG_NO_LABEL`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_labels(
    mesh: *const gcfseg_mesh,
    element: u32,
    out: *mut u32,
    len: usize,
) -> gcfseg_status {
    boundary(|| {
        let state = lock(mesh)?;
        let seg = segmentation(&state)?;
        let labels = match element {
            1 => &seg.vertex_labels,
            2 => &seg.face_labels,
            e => {
                return Err(Error::invalid_argument(format!(
                    "element = {e}: use GCFSEG_VERTEX (1) or GCFSEG_FACE (2)"
                )));
            }
        };
        unsafe { output_slice(out, len, labels.len(), "labels") }?.copy_from_slice(labels);
        Ok(())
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
    boundary(|| {
        let state = lock(mesh)?;
        let seg = fiedler_segmentation(&state)?;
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
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        unsafe { *out = fiedler_segmentation(&state)?.components.len() };
        Ok(())
    })
}

/// Entry `component` of a segmentation's per-component results, or INVALID_ARGUMENT naming
/// how many there are (`what`: "segmentation", "GCF segmentation").
fn component_of<'a, T>(components: &'a [T], component: usize, what: &str) -> Result<&'a T> {
    components.get(component).ok_or_else(|| {
        Error::invalid_argument(format!(
            "component {component} does not exist: the last {what} has {} components",
            components.len()
        ))
    })
}

/// Writes `values` into a caller's optional array of `n` elements (nothing when it is NULL).
/// Safety: a non-NULL `out` must hold `n` elements (the caller checked the capacity).
unsafe fn write_optional<T>(out: *mut T, n: usize, values: impl IntoIterator<Item = T>) {
    if !out.is_null() {
        let out = unsafe { std::slice::from_raw_parts_mut(out, n) };
        for (o, v) in out.iter_mut().zip(values) {
            *o = v;
        }
    }
}

/// Fills `*profile` with the Fiedler profile of `component` of the last segmentation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_fiedler_profile(
    mesh: *const gcfseg_mesh,
    component: usize,
    profile: *mut gcfseg_fiedler_profile,
) -> gcfseg_status {
    boundary(|| {
        if profile.is_null() {
            return Err(null("profile"));
        }
        let state = lock(mesh)?;
        let c = component_of(
            &fiedler_segmentation(&state)?.components,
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

fn default_gcf_params() -> gcfseg_gcf_params {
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
    }
}

/// Fills `*params` with this version's defaults (sizeof of the library's struct). From C and
/// C++ the header's macro of the same name passes the caller's sizeof to the sized function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_params_default(
    params: *mut gcfseg_gcf_params,
) -> gcfseg_status {
    boundary(|| {
        if params.is_null() {
            return Err(null("params"));
        }
        unsafe { params.write(default_gcf_params()) };
        Ok(())
    })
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

unsafe fn gcf_params(params: *const gcfseg_gcf_params) -> Result<GcfParams> {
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
    })
}

/// Makes sure the handle holds the metric of `params` (computing it when it holds none or
/// another one), and the GCF Laplacian that `GCFSEG_WEIGHTS_GCF` uses.
fn ensure_metric(
    mesh: &Mesh,
    memory_limit: usize,
    stored: &mut Option<GcfMetric>,
    cache: &mut SpectrumCache,
    params: &GcfParams,
    progress: &mut Progress,
) -> Result<()> {
    if let Some(m) = stored {
        if m.params.same_metric(&params.metric) {
            return Ok(());
        }
    }
    let metric = compute_gcf_metric(mesh, &params.metric, memory_limit, progress)?;
    cache.set_gcf_laplacian(gcf_laplacian(mesh, &metric)?);
    *stored = Some(metric);
    Ok(())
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
    boundary(|| {
        let mut guard = lock(mesh)?;
        let params = unsafe { gcf_params(params) }?;
        params.metric.validate()?;
        let state = &mut *guard;
        with_progress(&state.progress, |p| {
            ensure_metric(
                &state.mesh,
                state.memory_limit,
                &mut state.gcf_metric,
                &mut state.cache,
                &params,
                p,
            )?;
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
    boundary(|| {
        let mut guard = lock(mesh)?;
        guard.warnings.clear();
        let params = unsafe { gcf_params(params) }?;
        let state = &mut *guard;
        params.validate(&state.mesh)?;
        let seg = with_progress(&state.progress, |p| {
            let (mesh, limit) = (&state.mesh, state.memory_limit);
            p.within(0.0, 0.9, |p| {
                ensure_metric(
                    mesh,
                    limit,
                    &mut state.gcf_metric,
                    &mut state.cache,
                    &params,
                    p,
                )
            })?;
            let metric = state.gcf_metric.as_ref().expect("metric computed");
            p.within(0.9, 1.0, |p| gcf_segment(mesh, metric, &params, limit, p))
        })?;
        state.warnings = seg.warnings.clone();
        state.segmentation = Some(seg);
        state.segmented_by_gcf = true;
        Ok(())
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
    boundary(|| {
        let guard = lock(mesh)?;
        let params = unsafe { gcf_params(params) }?;
        let n = guard.mesh.n_vertices();
        let out = unsafe { output_slice(out, len, n, "out") }?;
        let field = with_progress(&guard.progress, |p| {
            gcf_distance(
                &guard.mesh,
                source_vertex as usize,
                &params.metric,
                guard.memory_limit,
                p,
            )
        })?;
        out.copy_from_slice(&field);
        Ok(())
    })
}

// ---- Segment export (issue 10): per-segment meshes and cut curves -------------------------

use crate::segment_export::{segment_boundaries, segment_mesh};

/// One segment of the last segmentation as a mesh of its own (`gcfseg_get_segment_mesh`): the
/// faces labelled `segment` in increasing face order, and the vertices they reference in
/// increasing vertex order (a vertex on a cut is in every segment with a face around it), so
/// `triangles` are the caller's triangles re-indexed. The counts are filled on every call; an
/// array is filled where its pointer is non-NULL, and then needs its capacity: call once with
/// NULL arrays to learn the sizes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_segment_mesh {
    /// Set by the caller to sizeof(gcfseg_segment_mesh).
    pub struct_size: usize,
    /// Out: vertices and faces of the segment.
    pub n_vertices: usize,
    pub n_faces: usize,
    /// In: capacity of `vertices`.
    pub vertex_capacity: usize,
    /// Out: the caller's vertex id of each local vertex.
    pub vertices: *mut u32,
    /// In: capacity of `faces`, in faces (`triangles` holds 3 × face_capacity indices).
    pub face_capacity: usize,
    /// Out: the caller's face id of each local triangle.
    pub faces: *mut u32,
    /// Out: 3 local vertex indices (into `vertices`) per face.
    pub triangles: *mut u32,
}

/// Every cut curve of the last segmentation (`gcfseg_get_boundaries`): chains of mesh edges
/// between faces of two different labels a < b (mesh border edges are not cuts; an edge of a
/// non-manifold fan with several labels is on the curve of every pair). A curve stops where
/// three or more segments meet and where it reaches the mesh border (open); otherwise it is
/// a loop (closed: its last vertex joins its first, no vertex repeated). Its first edge runs
/// the way the winding of its face in segment a does (segment a on the left of the curve on
/// an outward-oriented mesh). Curves come in order of (a, b), open before closed, then first
/// vertex; a loop starts at its smallest vertex. Counts are filled on every call; an array is
/// filled where its pointer is non-NULL and then needs its capacity: call once with NULL
/// arrays to learn the sizes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_boundaries {
    /// Set by the caller to sizeof(gcfseg_boundaries).
    pub struct_size: usize,
    /// Out: number of curves, and of points over all curves.
    pub n_curves: usize,
    pub n_points: usize,
    /// In: capacity of the per-curve arrays, in curves.
    pub curve_capacity: usize,
    /// Out: the two labels of each curve (2 per curve, the smaller first).
    pub labels: *mut u32,
    /// Out: 1 for a closed curve, 0 for an open one.
    pub closed: *mut u32,
    /// Out: number of points of each curve; curve i's points follow those of curves < i.
    pub point_counts: *mut usize,
    /// In: capacity of `points`.
    pub point_capacity: usize,
    /// Out: the vertex ids of all curves, one after the other.
    pub points: *mut u32,
}

/// Fills `*out` with segment `segment` of the last segmentation (Fiedler or GCF) as a mesh:
/// see `gcfseg_segment_mesh`. `segment` must be below `gcfseg_segment_count`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_segment_mesh(
    mesh: *const gcfseg_mesh,
    segment: u32,
    out: *mut gcfseg_segment_mesh,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        let seg = segmentation(&state)?;
        if segment as usize >= seg.count {
            return Err(Error::invalid_argument(format!(
                "segment {segment} does not exist: the last segmentation has {} segments",
                seg.count
            )));
        }
        let empty = gcfseg_segment_mesh {
            struct_size: std::mem::size_of::<gcfseg_segment_mesh>(),
            n_vertices: 0,
            n_faces: 0,
            vertex_capacity: 0,
            vertices: std::ptr::null_mut(),
            face_capacity: 0,
            faces: std::ptr::null_mut(),
            triangles: std::ptr::null_mut(),
        };
        let mut p = unsafe { read_versioned(out, empty, "gcfseg_segment_mesh", true) }?;
        let part = segment_mesh(&state.mesh, &seg.face_labels, segment)?;
        p.n_vertices = part.vertices.len();
        p.n_faces = part.faces.len();
        unsafe { write_versioned(out, p, "gcfseg_segment_mesh") }?;
        if !p.vertices.is_null() {
            check_capacity(
                p.n_vertices,
                p.vertex_capacity,
                "segment_mesh.vertex_capacity",
            )?;
        }
        if !(p.faces.is_null() && p.triangles.is_null()) {
            check_capacity(p.n_faces, p.face_capacity, "segment_mesh.face_capacity")?;
        }
        unsafe {
            if !p.vertices.is_null() {
                std::slice::from_raw_parts_mut(p.vertices, p.n_vertices)
                    .copy_from_slice(&part.vertices);
            }
            if !p.faces.is_null() {
                std::slice::from_raw_parts_mut(p.faces, p.n_faces).copy_from_slice(&part.faces);
            }
            if !p.triangles.is_null() {
                std::slice::from_raw_parts_mut(p.triangles, 3 * p.n_faces)
                    .copy_from_slice(part.triangles.as_flattened());
            }
        }
        Ok(())
    })
}

/// Fills `*out` with the cut curves of the last segmentation (Fiedler or GCF): see
/// `gcfseg_boundaries`. One segment gives no curve.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_boundaries(
    mesh: *const gcfseg_mesh,
    out: *mut gcfseg_boundaries,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        let seg = segmentation(&state)?;
        let empty = gcfseg_boundaries {
            struct_size: std::mem::size_of::<gcfseg_boundaries>(),
            n_curves: 0,
            n_points: 0,
            curve_capacity: 0,
            labels: std::ptr::null_mut(),
            closed: std::ptr::null_mut(),
            point_counts: std::ptr::null_mut(),
            point_capacity: 0,
            points: std::ptr::null_mut(),
        };
        let mut p = unsafe { read_versioned(out, empty, "gcfseg_boundaries", true) }?;
        let curves = segment_boundaries(&state.mesh, &seg.face_labels)?;
        p.n_curves = curves.len();
        p.n_points = curves.iter().map(|c| c.vertices.len()).sum();
        unsafe { write_versioned(out, p, "gcfseg_boundaries") }?;
        if !(p.labels.is_null() && p.closed.is_null() && p.point_counts.is_null()) {
            check_capacity(p.n_curves, p.curve_capacity, "boundaries.curve_capacity")?;
        }
        if !p.points.is_null() {
            check_capacity(p.n_points, p.point_capacity, "boundaries.point_capacity")?;
        }
        unsafe {
            let mut at = 0;
            for (i, c) in curves.iter().enumerate() {
                if !p.labels.is_null() {
                    *p.labels.add(2 * i) = c.labels[0];
                    *p.labels.add(2 * i + 1) = c.labels[1];
                }
                if !p.closed.is_null() {
                    *p.closed.add(i) = u32::from(c.closed);
                }
                if !p.point_counts.is_null() {
                    *p.point_counts.add(i) = c.vertices.len();
                }
                if !p.points.is_null() {
                    std::slice::from_raw_parts_mut(p.points.add(at), c.vertices.len())
                        .copy_from_slice(&c.vertices);
                }
                at += c.vertices.len();
            }
        }
        Ok(())
    })
}

// ---- Isotropic remeshing and homogenised Fiedler segmentation (issue 10) -------------------

use crate::homogenised_segmentation::fiedler_segment_homogenised;
use crate::isotropic_remeshing::{RemeshParams, isotropic_remesh_with_progress};

/// Parameters of `gcfseg_isotropic_remesh`, `gcfseg_fiedler_segment_homogenised` and
/// `gcfseg_gcf_segment_homogenised`. Fill with `gcfseg_remesh_params_default(&p)` (the header's
/// macro: `gcfseg_remesh_params_default_sized(&p, sizeof p)`), then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_remesh_params {
    /// sizeof(gcfseg_remesh_params), set by the default function.
    pub struct_size: usize,
    /// Target edge length L in the mesh's unit; 0 (default): that of an equilateral mesh of
    /// the input's area and vertex count, at most 2 % of the bounding-box diagonal.
    pub target_edge_length: f64,
    /// Split, collapse, flip, relax and project rounds, >= 1. Default 10.
    pub iterations: u32,
    /// Edges whose faces meet at a dihedral angle above this (degrees, in [0, 180]) are kept,
    /// as are border and non-manifold edges. Default 30.
    pub feature_angle_deg: f64,
}

fn default_remesh_params() -> gcfseg_remesh_params {
    let d = RemeshParams::default();
    gcfseg_remesh_params {
        struct_size: std::mem::size_of::<gcfseg_remesh_params>(),
        target_edge_length: d.target_edge_length,
        iterations: d.iterations as u32,
        feature_angle_deg: d.feature_angle_deg,
    }
}

/// Fills the first `size` bytes of `*params` (the caller's sizeof) with the defaults and sets
/// `struct_size` to the number of bytes filled.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_remesh_params_default_sized(
    params: *mut gcfseg_remesh_params,
    size: usize,
) -> gcfseg_status {
    boundary(|| unsafe {
        write_defaults_sized(
            params,
            size,
            default_remesh_params(),
            "gcfseg_remesh_params",
        )
    })
}

unsafe fn remesh_params(params: *const gcfseg_remesh_params) -> Result<RemeshParams> {
    let p = if params.is_null() {
        default_remesh_params()
    } else {
        unsafe {
            read_versioned(
                params,
                default_remesh_params(),
                "gcfseg_remesh_params",
                false,
            )
        }?
    };
    if !(p.target_edge_length >= 0.0 && p.target_edge_length.is_finite()) {
        return Err(Error::invalid_argument(format!(
            "target_edge_length = {}: it must be finite and >= 0 (0: the default)",
            p.target_edge_length
        )));
    }
    if p.iterations == 0 {
        return Err(Error::invalid_argument("iterations = 0: at least 1"));
    }
    if !(0.0..=180.0).contains(&p.feature_angle_deg) {
        return Err(Error::invalid_argument(format!(
            "feature_angle_deg = {}: it must be in [0, 180]",
            p.feature_angle_deg
        )));
    }
    Ok(RemeshParams {
        target_edge_length: p.target_edge_length,
        iterations: p.iterations as usize,
        feature_angle_deg: p.feature_angle_deg,
    })
}

/// Remeshes the handle's mesh isotropically (NULL params: the defaults) into a new handle
/// `*out` (free it with `gcfseg_mesh_free`; NULL on failure), which can be segmented like any
/// other. Degenerate faces with a repeated index are dropped, unreferenced vertices not
/// carried over; features (see `gcfseg_remesh_params`) keep their vertices in place.
/// `GCFSEG_TOO_LARGE`, before anything is allocated, when L would make more than 50 M faces
/// or need more than the handle's memory limit (about 200 bytes per face). Progress goes to
/// the handle's callback (stage "remesh", then per round "remesh-split", "remesh-collapse",
/// "remesh-flip", "remesh-relax", "remesh-project", at least every 4096 edges or vertices); a
/// false from it ends the call with `GCFSEG_CANCELLED`, `*out` NULL and the handle unchanged.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_isotropic_remesh(
    mesh: *const gcfseg_mesh,
    params: *const gcfseg_remesh_params,
    out: *mut *mut gcfseg_mesh,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        unsafe { *out = std::ptr::null_mut() };
        let state = lock(mesh)?;
        let params = unsafe { remesh_params(params) }?;
        let remeshed = with_progress(&state.progress, |p| {
            isotropic_remesh_with_progress(&state.mesh, &params, state.memory_limit, p)
        })?;
        let handle = new_handle(remeshed.mesh.positions, remeshed.mesh.triangles)?;
        unsafe { *out = handle };
        Ok(())
    })
}

/// Copies the handle's mesh: `positions` (3 per vertex, `positions_len` >= 3 × n_vertices) and
/// `triangles` (3 per face, `triangles_len` >= 3 × n_faces). Either may be NULL (not wanted;
/// its length is then ignored) and the other is still copied; both NULL is a no-op that
/// returns `GCFSEG_OK`. A non-NULL array that is too short gives `GCFSEG_BUFFER_TOO_SMALL`
/// and nothing is written. The counts are those of `gcfseg_mesh_info`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_get_geometry(
    mesh: *const gcfseg_mesh,
    positions: *mut f64,
    positions_len: usize,
    triangles: *mut u32,
    triangles_len: usize,
) -> gcfseg_status {
    boundary(|| {
        let state = lock(mesh)?;
        let m = &state.mesh;
        if !positions.is_null() {
            check_capacity(3 * m.n_vertices(), positions_len, "positions")?;
        }
        if !triangles.is_null() {
            check_capacity(3 * m.triangles.len(), triangles_len, "triangles")?;
        }
        if !positions.is_null() {
            let out = unsafe { std::slice::from_raw_parts_mut(positions, 3 * m.n_vertices()) };
            for (o, p) in out.chunks_exact_mut(3).zip(&m.positions) {
                o.copy_from_slice(&p.to_array());
            }
        }
        if !triangles.is_null() {
            unsafe { std::slice::from_raw_parts_mut(triangles, 3 * m.triangles.len()) }
                .copy_from_slice(m.triangles.as_flattened());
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
    boundary(|| {
        let mut guard = lock(mesh)?;
        guard.warnings.clear();
        let params = unsafe { fiedler_params(params, guard.mesh.n_vertices()) }?;
        let remesh = unsafe { remesh_params(remesh) }?;
        if params.weights == Weights::Gcf {
            return Err(Error::invalid_argument(
                "the homogenised segmentation computes its own mesh: use unit or cotangent weights",
            ));
        }
        let state = &mut *guard;
        let result = with_progress(&state.progress, |p| {
            fiedler_segment_homogenised(&state.mesh, &params, &remesh, state.memory_limit, p)
        })?;
        let mut seg = result.segmentation;
        seg.components.clear();
        state.warnings = seg.warnings.clone();
        state.segmentation = Some(seg);
        state.segmented_by_gcf = false;
        Ok(())
    })
}

/// The four measures of the Princeton Segmentation Benchmark (Chen, Golovinskiy, Funkhouser
/// 2009) between two face labelings of one mesh, as `gcfseg_compare_segmentations` reports
/// them: `a` is the segmentation under test, `b` the reference. All are 0 for identical
/// labelings (and for labelings that differ only in their label values).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct gcfseg_quality {
    /// Set by the caller to sizeof(gcfseg_quality); only that many bytes are written.
    pub struct_size: usize,
    /// 1 - Rand Index over unordered face pairs, counted by faces (the benchmark), in [0, 1].
    pub rand_index_error: f64,
    /// Hamming distance (missing_rate + false_alarm_rate) / 2, weighted by face area.
    pub hamming_distance: f64,
    /// Rm: area of each segment of b outside its best-overlapping segment of a, summed, over
    /// the total area (over-segmenting a raises it).
    pub missing_rate: f64,
    /// Rf: the same with a and b swapped (under-segmenting a raises it).
    pub false_alarm_rate: f64,
    /// Global and Local Consistency Error, counted by faces; 0 when one labeling refines the
    /// other.
    pub gce: f64,
    pub lce: f64,
    /// Mean graph-geodesic distance (Dijkstra along edges) from the cut vertices of each
    /// labeling to the nearest cut vertex of the other, both sides pooled, over
    /// `average_radius`. 0 when neither has a cut; +infinity when a cut vertex reaches no cut
    /// of the other labeling (it has none, or none in that connected component).
    pub cut_discrepancy: f64,
    /// Area-weighted mean distance of the surface (face centroids) to its area centroid.
    pub average_radius: f64,
    /// Distinct labels of a and of b.
    pub n_segments_a: usize,
    pub n_segments_b: usize,
    /// Vertices on the cuts of a and of b (endpoints of edges between differently labelled
    /// faces).
    pub n_cut_vertices_a: usize,
    pub n_cut_vertices_b: usize,
}

/// Compares two per-face labelings of `mesh` (`n_faces` labels each, any uint32 values; only
/// equality matters) with the Princeton benchmark's measures, into `*out` (whose
/// `struct_size` the caller sets). `labels_a` is the segmentation under test, `labels_b` the
/// reference (ground truth): only the missing and false-alarm rates depend on which is which.
/// Needs no segmentation on the handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_compare_segmentations(
    mesh: *const gcfseg_mesh,
    labels_a: *const u32,
    labels_b: *const u32,
    n_faces: usize,
    out: *mut gcfseg_quality,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let size = unsafe { *(out as *const usize) };
        if size < std::mem::size_of::<usize>() {
            return Err(Error::invalid_argument(format!(
                "out.struct_size is {size}: set it to sizeof(gcfseg_quality)"
            )));
        }
        let state = lock(mesh)?;
        let n = state.mesh.triangles.len();
        if n_faces != n {
            return Err(Error::invalid_argument(format!(
                "n_faces = {n_faces} but the mesh has {n} faces: give one label per face"
            )));
        }
        let a = unsafe { input_slice(labels_a, n_faces, "labels_a") }?;
        let b = unsafe { input_slice(labels_b, n_faces, "labels_b") }?;
        let q = crate::segmentation_quality::compare(&state.mesh, a, b)?;
        let value = gcfseg_quality {
            struct_size: std::mem::size_of::<gcfseg_quality>(),
            rand_index_error: q.rand_index_error,
            hamming_distance: q.hamming_distance,
            missing_rate: q.missing_rate,
            false_alarm_rate: q.false_alarm_rate,
            gce: q.gce,
            lce: q.lce,
            cut_discrepancy: q.cut_discrepancy,
            average_radius: q.average_radius,
            n_segments_a: q.n_segments_a,
            n_segments_b: q.n_segments_b,
            n_cut_vertices_a: q.n_cut_vertices_a,
            n_cut_vertices_b: q.n_cut_vertices_b,
        };
        unsafe { write_versioned(out, value, "gcfseg_quality") }
    })
}

/// The candidate cuts of one component's Fiedler profile, the evidence behind the automatic k
/// (k = 0): every local maximum of the filtered differences that the automatic cuts may take,
/// ranked as they take them (by decreasing topographic prominence, each at least a window
/// from those before it; the first k - 1 are the cuts for k segments). The automatic k cuts
/// at the peaks before the largest ratio prominences[i] / prominences[i + 1] among the peaks
/// of prominence >= `floor_ratio * level`, when that ratio is >= `gap_ratio` (else at none).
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
    /// Out: the segments the automatic k gives this component: 1 + the number of necks
    /// (before bands without a face are merged, which only tiny components see).
    pub automatic_k: usize,
    /// In: capacity of the two arrays.
    pub capacity: usize,
    /// Out: peak positions (indices into the sorted profile arrays), in ranked order.
    pub positions: *mut u32,
    /// Out: their prominences, in the unit of the filtered differences (non-increasing).
    pub prominences: *mut f64,
}

/// Fills `*peaks` with the ranked candidate cuts of `component` of the last Fiedler
/// segmentation, whatever its k (so a person can compare a given k with the automatic one).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_fiedler_peaks(
    mesh: *const gcfseg_mesh,
    component: usize,
    peaks: *mut gcfseg_fiedler_peaks,
) -> gcfseg_status {
    boundary(|| {
        if peaks.is_null() {
            return Err(null("peaks"));
        }
        let state = lock(mesh)?;
        let c = component_of(
            &fiedler_segmentation(&state)?.components,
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
        };
        let mut p = unsafe { read_versioned(peaks, empty, "gcfseg_fiedler_peaks", true) }?;
        let n = c.peaks.len();
        p.n_peaks = n;
        p.level = c.peak_level;
        p.floor_ratio = crate::fiedler_profile::PEAK_FLOOR;
        p.gap_ratio = crate::fiedler_profile::NECK_GAP;
        p.automatic_k = 1 + crate::fiedler_profile::automatic_cut_count(&c.peaks, c.peak_level);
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

// ---- issue 10: homogenised GCF and remesh progress ----

/// The GCF segmentation (`gcfseg_gcf_segment`) of the isotropically remeshed mesh (NULL
/// params, NULL remesh: the defaults), with labels for the handle's own vertices and faces by
/// the rule of `gcfseg_fiedler_segment_homogenised` (a face takes the label of the remeshed
/// face nearest its centroid, a vertex that of the remeshed face nearest it, ties to the
/// lowest remeshed face; segments no face receives are dropped, the rest renumbered). The
/// metric is computed on the remeshed mesh and dropped with it: the handle's own GCF metric
/// (from `gcfseg_compute_gcf_metric` or `gcfseg_gcf_segment`) is neither used nor changed, so
/// on a handle without one `GCFSEG_WEIGHTS_GCF` stays `GCFSEG_NOT_READY`. As after
/// `gcfseg_gcf_segment` the Fiedler getters return `GCFSEG_NOT_READY`; labels, count, segment
/// export and `gcfseg_fiedler_refine` work on the result. Parameters are checked before the
/// remeshing (k is best effort: more than the remeshed mesh allows gives the most it allows,
/// with a warning). Progress: the remesher's stages, the metric's, embedding and k-means,
/// "transfer labels"; cancelled, the call returns `GCFSEG_CANCELLED` and the earlier results
/// stay.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_segment_homogenised(
    mesh: *mut gcfseg_mesh,
    params: *const gcfseg_gcf_params,
    remesh: *const gcfseg_remesh_params,
) -> gcfseg_status {
    boundary(|| {
        let mut guard = lock(mesh)?;
        guard.warnings.clear();
        let params = unsafe { gcf_params(params) }?;
        let remesh = unsafe { remesh_params(remesh) }?;
        let state = &mut *guard;
        let result = with_progress(&state.progress, |p| {
            crate::homogenised_segmentation::gcf_segment_homogenised(
                &state.mesh,
                &params,
                &remesh,
                state.memory_limit,
                p,
            )
        })?;
        let mut seg = result.segmentation;
        seg.components.clear();
        state.warnings = seg.warnings.clone();
        state.segmentation = Some(seg);
        state.segmented_by_gcf = true;
        Ok(())
    })
}

// ---- issue 9: GCF automatic k ----

/// The evidence behind the k of one component of the last GCF segmentation: the largest
/// eigenvalues of its N = Sigma^-1/2 W Sigma^-1/2 (the GCF paper's Sect. 3.3.3) and their gaps.
/// The automatic k (k = 0) is the k in 2 ..= `max_k` with the largest gap `gaps[k - 1]`
/// (the smallest such k on ties), at most the component's vertex count; it is never 1.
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
    /// Out: the k the rule gives this component, whatever k the segmentation was given.
    pub automatic_k: usize,
    /// Out: the clusters k-means was asked for on this component (the given k, or the
    /// automatic one, at most the vertex count); clusters that label no face are merged after.
    pub k: usize,
    /// Out: the rule's largest k (10).
    pub max_k: usize,
    /// Out: the rule's clamp of the eigenvalues (0.01).
    pub epsilon: f64,
    /// In: capacity of the two arrays.
    pub capacity: usize,
    /// Out: the eigenvalues, largest first.
    pub eigenvalues: *mut f64,
    /// Out: the gap after each eigenvalue (see above).
    pub gaps: *mut f64,
}

/// The last segmentation, when it was made by `gcfseg_gcf_segment`.
fn gcf_segmentation(state: &HandleState) -> Result<&Segmentation> {
    let seg = segmentation(state)?;
    if !state.segmented_by_gcf {
        return Err(Error::not_ready(
            "the last segmentation was not made by gcfseg_gcf_segment (a Fiedler segmentation or a refinement replaced it): call gcfseg_gcf_segment",
        ));
    }
    Ok(seg)
}

/// Number of connected components of the last GCF segmentation (each has its own k and
/// `gcfseg_get_gcf_spectrum`), components without area included.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_gcf_component_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        let n = gcf_segmentation(&state)?.gcf_components.len();
        unsafe { *out = n };
        Ok(())
    })
}

/// Fills `*spectrum` with the eigenvalues, gaps and k of `component` of the last GCF
/// segmentation, whatever its k (so a person can compare a given k with the automatic one).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_gcf_spectrum(
    mesh: *const gcfseg_mesh,
    component: usize,
    spectrum: *mut gcfseg_gcf_spectrum,
) -> gcfseg_status {
    boundary(|| {
        if spectrum.is_null() {
            return Err(null("spectrum"));
        }
        let state = lock(mesh)?;
        let c = component_of(
            &gcf_segmentation(&state)?.gcf_components,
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
        };
        let mut p = unsafe { read_versioned(spectrum, empty, "gcfseg_gcf_spectrum", true) }?;
        let n = c.eigenvalues.len();
        p.n_vertices = c.n_vertices;
        p.n_eigenvalues = n;
        p.automatic_k = c.automatic_k;
        p.k = c.k;
        p.max_k = crate::gcf_segmentation::AUTO_K_MAX;
        p.epsilon = crate::gcf_segmentation::AUTO_K_EPSILON;
        unsafe { write_versioned(spectrum, p, "gcfseg_gcf_spectrum") }?;
        if !(p.eigenvalues.is_null() && p.gaps.is_null()) {
            check_capacity(n, p.capacity, "spectrum.capacity")?;
        }
        let gaps = crate::gcf_segmentation::eigengaps(&c.eigenvalues);
        unsafe {
            write_optional(p.eigenvalues, n, c.eigenvalues.iter().copied());
            write_optional(p.gaps, n, gaps);
        }
        Ok(())
    })
}

// ---- issue 28: best effort, and the warnings that say so ----

/// The number of warnings of the last segmentation call on this handle into `*out`: 0 when
/// the method did as asked, and after a failed call (the warnings are cleared when a
/// segmentation call starts). The segmentation calls (`gcfseg_fiedler_segment`,
/// `gcfseg_fiedler_refine`, `gcfseg_gcf_segment` and their `_homogenised` forms) follow one
/// rule when asked for more than the mesh allows: they do the best possible and return
/// `GCFSEG_OK` with a warning. A k larger than the vertex count, than the separated maxima of
/// every component's Fiedler profile, or than the distinct points of a GCF embedding (fewer
/// dimensions than k) gives each component the most segments it allows, and the warning
/// "k = <k> is more than the mesh allows: <why>, so at most k = <r>; segmented with k = <r>"
/// (for `gcfseg_fiedler_refine` prefixed by "refining segment <s>: "). Parameters invalid
/// whatever the mesh (a window outside (0, 1), a NaN or negative value, an unknown enum value,
/// thresholds that leave a band empty) still fail with `GCFSEG_INVALID_ARGUMENT`. Other calls
/// leave the warnings as they are.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_warning_count(
    mesh: *const gcfseg_mesh,
    out: *mut usize,
) -> gcfseg_status {
    boundary(|| {
        if out.is_null() {
            return Err(null("out"));
        }
        let state = lock(mesh)?;
        unsafe { *out = state.warnings.len() };
        Ok(())
    })
}

/// Copies warning `index` (0 ≤ index < `gcfseg_warning_count`) of the last segmentation call
/// into `buf`, as `gcfseg_last_error_message` does: NUL-terminated, truncated to `len - 1`
/// bytes of UTF-8 (`buf` may be NULL when `len` is 0, to ask for the length). Returns the
/// warning's full length in bytes, without the NUL; a warning is never empty, so 0 means
/// there is none: `index` out of range, `mesh` NULL or busy (`buf` then gets "" when `len` >
/// 0, and `gcfseg_last_error_message` says which).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_get_warning(
    mesh: *const gcfseg_mesh,
    index: usize,
    buf: *mut c_char,
    len: usize,
) -> usize {
    let mut needed = 0usize;
    let _ = boundary(|| {
        if !buf.is_null() && len > 0 {
            unsafe { *buf = 0 };
        }
        let state = lock(mesh)?;
        let w = state.warnings.get(index).ok_or_else(|| {
            Error::invalid_argument(format!(
                "warning {index} does not exist: the last segmentation call left {}",
                state.warnings.len()
            ))
        })?;
        if !buf.is_null() && len > 0 {
            let n = w.len().min(len - 1);
            unsafe {
                std::ptr::copy_nonoverlapping(w.as_ptr(), buf as *mut u8, n);
                *buf.add(n) = 0;
            }
        }
        needed = w.len();
        Ok(())
    });
    needed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn last_message() -> String {
        let needed = unsafe { gcfseg_last_error_message(std::ptr::null_mut(), 0) };
        let mut buf = vec![0 as c_char; needed + 1];
        unsafe { gcfseg_last_error_message(buf.as_mut_ptr(), buf.len()) };
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn a_panic_becomes_internal_error_with_its_message() {
        let status = boundary(|| panic!("boom at triangle 3"));
        assert_eq!(status, GCFSEG_INTERNAL_ERROR);
        assert_eq!(
            last_message(),
            "internal error (a bug in gcfseg): boom at triangle 3"
        );
        assert_eq!(boundary(|| Ok(())), GCFSEG_OK);
        assert_eq!(last_message(), "");
    }

    #[test]
    fn a_handle_whose_call_panicked_stays_usable() {
        let pos = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let tri = [0u32, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let mut mesh = std::ptr::null_mut();
        assert_eq!(
            unsafe { gcfseg_mesh_new(pos.as_ptr(), 4, tri.as_ptr(), 4, &mut mesh) },
            GCFSEG_OK
        );
        // Poison the handle's lock the way a panic inside a call would.
        let handle = unsafe { &*mesh };
        let _ = std::panic::catch_unwind(AssertUnwindSafe(|| {
            let _guard = handle.state.lock().unwrap();
            panic!("inside a call");
        }));
        assert!(handle.state.is_poisoned());
        let mut params = default_fiedler_params();
        params.k = 1;
        assert_eq!(unsafe { gcfseg_fiedler_segment(mesh, &params) }, GCFSEG_OK);
        let mut count = 0usize;
        assert_eq!(unsafe { gcfseg_segment_count(mesh, &mut count) }, GCFSEG_OK);
        assert!(count >= 1);
        unsafe { gcfseg_mesh_free(mesh) };
    }

    #[test]
    fn every_error_kind_has_its_own_status() {
        use std::collections::BTreeSet;
        let kinds = [
            ErrorKind::NullPointer,
            ErrorKind::InvalidMesh,
            ErrorKind::InvalidArgument,
            ErrorKind::NotReady,
            ErrorKind::BufferTooSmall,
            ErrorKind::TooLarge,
            ErrorKind::NumericalFailure,
            ErrorKind::Cancelled,
            ErrorKind::Busy,
            ErrorKind::Internal,
        ];
        let codes: BTreeSet<i32> = kinds.iter().map(|&k| status_of(k) as i32).collect();
        assert_eq!(codes, (1..=10).collect());
        for c in 0..=10 {
            let s = unsafe { std::ffi::CStr::from_ptr(gcfseg_status_str(c)) };
            assert_ne!(s.to_str().unwrap(), "unknown status");
        }
    }
}
