//! Isotropic remeshing: its parameters, and a new handle holding the remeshed mesh.

use crate::call::*;
use crate::handle::*;
use crate::progress::*;
use crate::status::*;
use gcfseg_core::error::{Error, Result};
use gcfseg_core::geometry::isotropic_remeshing::{RemeshParams, isotropic_remesh_with_progress};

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

pub(crate) fn default_remesh_params() -> gcfseg_remesh_params {
    let d = RemeshParams::default();
    gcfseg_remesh_params {
        struct_size: std::mem::size_of::<gcfseg_remesh_params>(),
        target_edge_length: d.target_edge_length,
        iterations: d.iterations as u32,
        feature_angle_deg: d.feature_angle_deg,
    }
}

/// Fills `*params` with this version's defaults, `struct_size` included: it writes
/// sizeof(gcfseg_remesh_params) of the library. As for the other parameter structs, the
/// header's macro of the same name calls `gcfseg_remesh_params_default_sized` with the
/// caller's sizeof instead, so that a caller built against an older header is never overrun.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gcfseg_remesh_params_default(
    params: *mut gcfseg_remesh_params,
) -> gcfseg_status {
    boundary(|| unsafe { write_defaults(params, default_remesh_params()) })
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

pub(crate) unsafe fn remesh_params(params: *const gcfseg_remesh_params) -> Result<RemeshParams> {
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
            isotropic_remesh_with_progress(
                state.session.mesh(),
                &params,
                state.session.memory_limit,
                p,
            )
        })?;
        let handle = new_handle(remeshed.mesh.positions, remeshed.mesh.triangles)?;
        unsafe { *out = handle };
        Ok(())
    })
}
