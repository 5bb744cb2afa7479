"""The C API's GCF functions by ctypes, for the plugin tests' reference results.

The Python binding (bindings/python) has no GCF methods yet (Mesh.gcf_metric and
Mesh.gcf_segment raise NotImplementedError), so these call gcfseg_gcf_segment,
gcfseg_compute_gcf_metric and gcfseg_gcf_distance directly on the handle of a gcfseg.Mesh,
through the binding's own loaded library (the very libgcfseg.so installed beside the plugin).
The labels and the Fiedler segmentation are then read with the binding as usual. Once the
binding has GCF methods, the checks can call them instead.
"""

from ctypes import POINTER, Structure, byref, c_double, c_int, c_size_t, c_uint32, c_uint64, c_void_p, sizeof

import numpy as np

import gcfseg
from gcfseg._library import lib
from gcfseg.errors import last_error_message

INITIAL_METRICS = ("heat", "dijkstra", "euclidean", "gps")  # gcfseg_initial_metric values
MODES = ("auto", "exact", "landmark")  # gcfseg_metric_mode values


class GcfParams(Structure):
    """``gcfseg_gcf_params``, field for field as in include/gcfseg.h."""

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
    ]


lib.gcfseg_gcf_params_default_sized.restype = c_int
lib.gcfseg_gcf_params_default_sized.argtypes = [POINTER(GcfParams), c_size_t]
lib.gcfseg_compute_gcf_metric.restype = c_int
lib.gcfseg_compute_gcf_metric.argtypes = [c_void_p, POINTER(GcfParams)]
lib.gcfseg_gcf_segment.restype = c_int
lib.gcfseg_gcf_segment.argtypes = [c_void_p, POINTER(GcfParams)]
lib.gcfseg_gcf_distance.restype = c_int
lib.gcfseg_gcf_distance.argtypes = [c_void_p, c_uint32, POINTER(GcfParams), POINTER(c_double), c_size_t]


class GcfError(RuntimeError):
    pass


def _check(status, what):
    if status != 0:
        raise GcfError(f"{what}: {lib.gcfseg_status_str(status).decode()}: {last_error_message()}")


def params(k=None, initial_metric=None, mode=None, landmarks=None, iterations=None, time_step=None,
           sigma=None, feature_weight=None, split_connected=None, flow_vertices=None):
    """The library's defaults, then the given fields (enums by name)."""
    p = GcfParams()
    _check(lib.gcfseg_gcf_params_default_sized(byref(p), sizeof(p)), "gcfseg_gcf_params_default_sized")
    assert p.struct_size == sizeof(p), f"the library's gcfseg_gcf_params is {p.struct_size} bytes, ours {sizeof(p)}"
    given = dict(k=k, landmarks=landmarks, iterations=iterations, time_step=time_step, sigma=sigma,
                 feature_weight=feature_weight)
    for name, value in given.items():
        if value is not None:
            setattr(p, name, value)
    if initial_metric is not None:
        p.initial_metric = INITIAL_METRICS.index(initial_metric)
    if mode is not None:
        p.mode = MODES.index(mode)
    if split_connected is not None:
        p.split_connected = 1 if split_connected else 0
    if flow_vertices is not None:
        # The plugin's -1 is the C API's UINT32_MAX (flows on the mesh itself).
        p.flow_vertices = 0xFFFFFFFF if flow_vertices == -1 else flow_vertices
    return p


def defaults():
    p = params()
    return {name: getattr(p, name) for name, _ in GcfParams._fields_}


def gcf_segment(mesh: gcfseg.Mesh, **fields) -> None:
    """gcfseg_gcf_segment on the binding's handle; read the labels with mesh.labels()."""
    p = params(**fields)
    _check(lib.gcfseg_gcf_segment(mesh._handle, byref(p)), "gcfseg_gcf_segment")


def compute_default_metric(mesh: gcfseg.Mesh) -> None:
    """gcfseg_compute_gcf_metric with the defaults: what the plugin does before GCF weights."""
    p = params()
    _check(lib.gcfseg_compute_gcf_metric(mesh._handle, byref(p)), "gcfseg_compute_gcf_metric")


def gcf_distance(mesh: gcfseg.Mesh, source: int, **fields) -> np.ndarray:
    p = params(**fields)
    out = np.empty(mesh.n_vertices, dtype=np.float64)
    _check(lib.gcfseg_gcf_distance(mesh._handle, source, byref(p), out.ctypes.data_as(POINTER(c_double)),
                                   out.size), "gcfseg_gcf_distance")
    return out
