//! The mesh handle: creation from the caller's arrays, statistics, memory limit, geometry,
//! and the lock that makes a second concurrent call on one handle `GCFSEG_BUSY`.

use crate::call::*;
use crate::progress::*;
use crate::status::*;
use crate::*;
use gcfseg_core::error::{Error, ErrorKind, Result};
use gcfseg_core::geometry::mesh::{Mesh, MeshInfo};
use gcfseg_core::session::Session;
use glam::DVec3;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard, TryLockError};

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

/// An opaque mesh handle: a copy of the caller's mesh plus the results computed on it.
pub struct gcfseg_mesh {
    pub(crate) state: Mutex<HandleState>,
}

pub(crate) struct HandleState {
    /// The mesh, the results computed on it and the rule for reusing them.
    pub(crate) session: Session,
    pub(crate) progress: ProgressHook,
    /// The warnings of the last segmentation call (`gcfseg_warning_count`).
    pub(crate) warnings: Vec<String>,
}

/// Locks a handle for one call; a second concurrent call gets `GCFSEG_BUSY`. A handle whose
/// previous call panicked loses its results (they may be half-written) but stays usable.
pub(crate) fn lock(mesh: *const gcfseg_mesh) -> Result<MutexGuard<'static, HandleState>> {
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
            g.session.clear_results();
            g.warnings.clear();
            Ok(g)
        }
    }
}

/// The frame of every call on a handle: the panic boundary, the handle's lock, then `work` on
/// its state; its outcome (or a caught panic) becomes the call's status and message.
pub(crate) fn on_handle(
    mesh: *const gcfseg_mesh,
    work: impl FnOnce(&mut HandleState) -> Result<()>,
) -> gcfseg_status {
    boundary(|| work(&mut *lock(mesh)?))
}

/// The frame of a segmentation call: as `on_handle`, with the handle's warnings cleared
/// first and, on success, set to those of the segmentation the call stored.
pub(crate) fn segmentation_call(
    mesh: *const gcfseg_mesh,
    work: impl FnOnce(&mut HandleState) -> Result<()>,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        state.warnings.clear();
        work(state)?;
        state.warnings = state.session.segmentation()?.0.warnings.clone();
        Ok(())
    })
}

pub(crate) fn new_handle(
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
) -> Result<*mut gcfseg_mesh> {
    let mesh = Mesh::new(positions, triangles)?;
    let memory_limit = usize::try_from(GCFSEG_DEFAULT_MEMORY_LIMIT).unwrap_or(usize::MAX);
    let state = HandleState {
        session: Session::new(mesh, memory_limit),
        progress: ProgressHook {
            callback: None,
            user_data: std::ptr::null_mut(),
        },
        warnings: Vec::new(),
    };
    Ok(Box::into_raw(Box::new(gcfseg_mesh {
        state: Mutex::new(state),
    })))
}

pub(crate) unsafe fn mesh_new_impl<F: Copy + Into<f64>>(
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
    on_handle(mesh, |state| {
        if out.is_null() {
            return Err(null("out"));
        }
        let i: MeshInfo = state.session.mesh().topology.info;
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

/// Bounds the memory of one computation on this handle (factor, bases, dense matrices), in
/// bytes; work that would need more fails with `GCFSEG_TOO_LARGE`. 0 restores the default
/// (`GCFSEG_DEFAULT_MEMORY_LIMIT`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_mesh_set_memory_limit(
    mesh: *mut gcfseg_mesh,
    bytes: u64,
) -> gcfseg_status {
    on_handle(mesh, |state| {
        let bytes = if bytes == 0 {
            GCFSEG_DEFAULT_MEMORY_LIMIT
        } else {
            bytes
        };
        state.session.memory_limit = usize::try_from(bytes).unwrap_or(usize::MAX);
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
    on_handle(mesh, |state| {
        let m = state.session.mesh();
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
