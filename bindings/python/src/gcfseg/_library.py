"""Finding, loading and declaring the shared library ``libgcfseg``.

Everything in this module mirrors ``include/gcfseg.h`` one to one: the structs are
``ctypes.Structure`` subclasses with the header's fields in the header's order, and every
exported function gets its ``argtypes``/``restype``. Nothing here computes.

The library is loaded with :class:`ctypes.CDLL` (not ``PyDLL``), so the GIL is released for
the whole duration of every foreign call: Python threads working on different meshes run in
parallel. Progress callbacks re-acquire the GIL while they run.

Where the library is looked for, in order:

1. ``$GCFSEG_LIBRARY`` when it is set (an explicit override: only that path is tried);
2. next to this file (the copy ``pip install`` bundles into the package);
3. ``target/release`` then ``target/debug`` of the source checkout this file sits in, when the
   package is used straight from ``bindings/python/src`` (development, editable installs);
4. the system's search path (``ctypes.util.find_library("gcfseg")``).

When none loads, :class:`LibraryNotFoundError` lists every path tried and why it failed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from ctypes import (
    CFUNCTYPE,
    POINTER,
    Structure,
    c_bool,
    c_char,
    c_char_p,
    c_double,
    c_float,
    c_int,
    c_size_t,
    c_uint32,
    c_uint64,
    c_void_p,
)
from pathlib import Path
from typing import List, Tuple

__all__ = [
    "ABI_VERSION",
    "LIBRARY_FILENAME",
    "LibraryNotFoundError",
    "FiedlerParams",
    "FiedlerProfileStruct",
    "GcfParams",
    "MeshStatsStruct",
    "PROGRESS_FN",
    "lib",
    "library_path",
    "load_library",
]

#: ``GCFSEG_ABI_VERSION`` of the header these declarations were written from.
ABI_VERSION = 1

if sys.platform == "darwin":
    LIBRARY_FILENAME = "libgcfseg.dylib"
elif sys.platform == "win32":
    LIBRARY_FILENAME = "gcfseg.dll"
else:
    LIBRARY_FILENAME = "libgcfseg.so"


class LibraryNotFoundError(ImportError):
    """The shared library could not be found or loaded; the message lists every path tried."""

    def __init__(self, message: str, tried: List[Tuple[str, str]]):
        super().__init__(message)
        #: ``(path, reason)`` for every candidate that was tried.
        self.tried = tried


# --------------------------------------------------------------------------------------------
# Structs: field for field as in include/gcfseg.h.
# --------------------------------------------------------------------------------------------


class MeshStatsStruct(Structure):
    """``gcfseg_mesh_stats``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("n_vertices", c_size_t),
        ("n_faces", c_size_t),
        ("n_edges", c_size_t),
        ("n_components", c_size_t),
        ("n_boundary_edges", c_size_t),
        ("n_nonmanifold_edges", c_size_t),
        ("n_nonmanifold_vertices", c_size_t),
        ("n_degenerate_faces", c_size_t),
        ("n_duplicate_faces", c_size_t),
        ("n_unreferenced_vertices", c_size_t),
        ("surface_area", c_double),
        ("bbox_diagonal", c_double),
    ]


class FiedlerParams(Structure):
    """``gcfseg_fiedler_params``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("k", c_uint32),
        ("weights", c_uint32),
        ("window", c_double),
        ("thresholds", POINTER(c_double)),
        ("n_thresholds", c_size_t),
        ("split_connected", c_uint32),
        ("filter", c_uint32),
        ("raw_boundaries", c_uint32),
    ]


class FiedlerProfileStruct(Structure):
    """``gcfseg_fiedler_profile``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("n_vertices", c_size_t),
        ("window", c_size_t),
        ("n_cuts", c_size_t),
        ("lambda2", c_double),
        ("lambda3", c_double),
        ("multiplicity", c_uint32),
        ("capacity", c_size_t),
        ("vertices", POINTER(c_uint32)),
        ("sorted", POINTER(c_double)),
        ("second_diff", POINTER(c_double)),
        ("filtered", POINTER(c_double)),
        ("cut_capacity", c_size_t),
        ("cut_positions", POINTER(c_uint32)),
        ("thresholds", POINTER(c_double)),
    ]


class SegmentMeshStruct(Structure):
    """``gcfseg_segment_mesh``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("n_vertices", c_size_t),
        ("n_faces", c_size_t),
        ("vertex_capacity", c_size_t),
        ("vertices", POINTER(c_uint32)),
        ("face_capacity", c_size_t),
        ("faces", POINTER(c_uint32)),
        ("triangles", POINTER(c_uint32)),
    ]


class BoundariesStruct(Structure):
    """``gcfseg_boundaries``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("n_curves", c_size_t),
        ("n_points", c_size_t),
        ("curve_capacity", c_size_t),
        ("labels", POINTER(c_uint32)),
        ("closed", POINTER(c_uint32)),
        ("point_counts", POINTER(c_size_t)),
        ("point_capacity", c_size_t),
        ("points", POINTER(c_uint32)),
    ]


class RemeshParams(Structure):
    """``gcfseg_remesh_params``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("target_edge_length", c_double),
        ("iterations", c_uint32),
        ("feature_angle_deg", c_double),
    ]


class GcfParams(Structure):
    """``gcfseg_gcf_params``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("k", c_uint32),
        ("initial_metric", c_uint32),
        ("mode", c_uint32),
        ("landmarks", c_uint32),
        ("iterations", c_uint32),
        ("threads", c_uint32),
        ("dims", c_uint32),
        ("restarts", c_uint32),
        ("split_connected", c_uint32),
        ("time_step", c_double),
        ("tolerance", c_double),
        ("feature_weight", c_double),
        ("sigma", c_double),
        ("seed", c_uint64),
        ("flow_vertices", c_uint32),
        ("raw_boundaries", c_uint32),
    ]


class QualityStruct(Structure):
    """``gcfseg_quality``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("rand_index_error", c_double),
        ("hamming_distance", c_double),
        ("missing_rate", c_double),
        ("false_alarm_rate", c_double),
        ("gce", c_double),
        ("lce", c_double),
        ("cut_discrepancy", c_double),
        ("average_radius", c_double),
        ("n_segments_a", c_size_t),
        ("n_segments_b", c_size_t),
        ("n_cut_vertices_a", c_size_t),
        ("n_cut_vertices_b", c_size_t),
    ]


class FiedlerPeaksStruct(Structure):
    """``gcfseg_fiedler_peaks``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("n_peaks", c_size_t),
        ("level", c_double),
        ("floor_ratio", c_double),
        ("gap_ratio", c_double),
        ("automatic_k", c_size_t),
        ("capacity", c_size_t),
        ("positions", POINTER(c_uint32)),
        ("prominences", POINTER(c_double)),
        ("peak_rule_k", c_size_t),
    ]


class GcfSpectrumStruct(Structure):
    """``gcfseg_gcf_spectrum``."""

    _fields_ = [
        ("struct_size", c_size_t),
        ("n_vertices", c_size_t),
        ("n_eigenvalues", c_size_t),
        ("automatic_k", c_size_t),
        ("k", c_size_t),
        ("max_k", c_size_t),
        ("epsilon", c_double),
        ("capacity", c_size_t),
        ("eigenvalues", POINTER(c_double)),
        ("gaps", POINTER(c_double)),
        ("eigengap_k", c_size_t),
    ]


#: ``gcfseg_progress_fn``: ``bool (*)(void *user_data, float fraction, const char *stage)``.
PROGRESS_FN = CFUNCTYPE(c_bool, c_void_p, c_float, c_char_p)

_MESH_P = c_void_p  # gcfseg_mesh * (opaque)

# name: (restype, argtypes)
_PROTOTYPES = {
    "gcfseg_version": (c_char_p, []),
    "gcfseg_abi_version": (c_uint32, []),
    "gcfseg_status_str": (c_char_p, [c_int]),
    "gcfseg_last_error_message": (c_size_t, [POINTER(c_char), c_size_t]),
    "gcfseg_mesh_new": (
        c_int,
        [POINTER(c_double), c_size_t, POINTER(c_uint32), c_size_t, POINTER(_MESH_P)],
    ),
    "gcfseg_mesh_new_float": (
        c_int,
        [POINTER(c_float), c_size_t, POINTER(c_uint32), c_size_t, POINTER(_MESH_P)],
    ),
    "gcfseg_mesh_free": (None, [_MESH_P]),
    "gcfseg_mesh_info": (c_int, [_MESH_P, POINTER(MeshStatsStruct)]),
    "gcfseg_mesh_set_progress": (c_int, [_MESH_P, PROGRESS_FN, c_void_p]),
    "gcfseg_mesh_set_memory_limit": (c_int, [_MESH_P, c_uint64]),
    "gcfseg_fiedler_params_default": (c_int, [c_void_p]),
    "gcfseg_fiedler_segment": (c_int, [_MESH_P, POINTER(FiedlerParams)]),
    "gcfseg_fiedler_refine": (c_int, [_MESH_P, c_uint32, POINTER(FiedlerParams)]),
    "gcfseg_segment_count": (c_int, [_MESH_P, POINTER(c_size_t)]),
    "gcfseg_get_labels": (c_int, [_MESH_P, c_uint32, POINTER(c_uint32), c_size_t]),
    "gcfseg_get_fiedler_vector": (c_int, [_MESH_P, POINTER(c_double), c_size_t]),
    "gcfseg_fiedler_component_count": (c_int, [_MESH_P, POINTER(c_size_t)]),
    "gcfseg_get_fiedler_profile": (c_int, [_MESH_P, c_size_t, POINTER(FiedlerProfileStruct)]),
    "gcfseg_gcf_params_default_sized": (c_int, [POINTER(GcfParams), c_size_t]),
    "gcfseg_compute_gcf_metric": (c_int, [_MESH_P, POINTER(GcfParams)]),
    "gcfseg_gcf_segment": (c_int, [_MESH_P, POINTER(GcfParams)]),
    "gcfseg_gcf_distance": (
        c_int, [_MESH_P, c_uint32, POINTER(GcfParams), POINTER(c_double), c_size_t]),
    "gcfseg_compare_segmentations": (
        c_int,
        [_MESH_P, POINTER(c_uint32), POINTER(c_uint32), c_size_t, POINTER(QualityStruct)],
    ),
    "gcfseg_get_fiedler_peaks": (c_int, [_MESH_P, c_size_t, POINTER(FiedlerPeaksStruct)]),
    "gcfseg_gcf_component_count": (c_int, [_MESH_P, POINTER(c_size_t)]),
    "gcfseg_get_gcf_spectrum": (c_int, [_MESH_P, c_size_t, POINTER(GcfSpectrumStruct)]),
    "gcfseg_get_segment_mesh": (c_int, [_MESH_P, c_uint32, POINTER(SegmentMeshStruct)]),
    "gcfseg_get_boundaries": (c_int, [_MESH_P, POINTER(BoundariesStruct)]),
    "gcfseg_remesh_params_default_sized": (c_int, [POINTER(RemeshParams), c_size_t]),
    "gcfseg_isotropic_remesh": (c_int, [_MESH_P, POINTER(RemeshParams), POINTER(_MESH_P)]),
    "gcfseg_mesh_get_geometry": (
        c_int, [_MESH_P, POINTER(c_double), c_size_t, POINTER(c_uint32), c_size_t]),
    "gcfseg_fiedler_segment_homogenised": (
        c_int, [_MESH_P, POINTER(FiedlerParams), POINTER(RemeshParams)]),
    "gcfseg_gcf_segment_homogenised": (
        c_int, [_MESH_P, POINTER(GcfParams), POINTER(RemeshParams)]),
    "gcfseg_warning_count": (c_int, [_MESH_P, POINTER(c_size_t)]),
    "gcfseg_get_warning": (c_size_t, [_MESH_P, c_size_t, POINTER(c_char), c_size_t]),
}


def _candidates() -> List[Path]:
    override = os.environ.get("GCFSEG_LIBRARY")
    if override:
        return [Path(override)]
    here = Path(__file__).resolve().parent
    out = [here / LIBRARY_FILENAME]
    # bindings/python/src/gcfseg/_library.py: the repository root is four levels up.
    if len(here.parents) >= 4:
        root = here.parents[3]
        if (root / "Cargo.toml").is_file():
            cargo_target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
            out += [cargo_target / "release" / LIBRARY_FILENAME,
                    cargo_target / "debug" / LIBRARY_FILENAME]
    return out


def _declare(dll: ctypes.CDLL) -> None:
    for name, (restype, argtypes) in _PROTOTYPES.items():
        fn = getattr(dll, name)  # AttributeError: caught by the caller
        fn.restype = restype
        fn.argtypes = argtypes


def load_library() -> Tuple[ctypes.CDLL, str]:
    """Finds and loads the library; returns it with the path it came from.

    Raises :class:`LibraryNotFoundError` naming every path tried when none is usable (missing,
    not loadable, lacking a function, or of another ABI version).
    """
    tried: List[Tuple[str, str]] = []
    paths: List[str] = [str(p) for p in _candidates()]
    if not os.environ.get("GCFSEG_LIBRARY"):
        found = ctypes.util.find_library("gcfseg")
        if found:
            paths.append(found)
        else:
            tried.append(("find_library('gcfseg')", "not on the system's library path"))
    for path in paths:
        if os.sep in path and not os.path.exists(path):
            tried.append((path, "no such file"))
            continue
        try:
            dll = ctypes.CDLL(path)
        except OSError as e:
            tried.append((path, f"cannot be loaded: {e}"))
            continue
        try:
            _declare(dll)
        except AttributeError as e:
            tried.append((path, f"is not a usable libgcfseg: {e}"))
            continue
        abi = dll.gcfseg_abi_version()
        if abi != ABI_VERSION:
            tried.append((path, f"has ABI version {abi}, this package needs {ABI_VERSION}"))
            continue
        return dll, path
    lines = "\n".join(f"  - {p}: {why}" for p, why in tried)
    message = (
        f"gcfseg: cannot load the shared library {LIBRARY_FILENAME}. Tried:\n{lines}\n"
        "Reinstall the package from the repository (pip install ./bindings/python builds and "
        "bundles the library; it needs cargo), or set GCFSEG_LIBRARY to the path of a built "
        f"{LIBRARY_FILENAME}."
    )
    raise LibraryNotFoundError(message, tried)


lib, library_path = load_library()
