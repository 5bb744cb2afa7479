"""The :class:`Mesh` handle, the Fiedler and GCF segmentations and their result types.

Style (closest to pymeshlab and scipy): a :class:`Mesh` owns one C handle; a segmentation is
a method that computes on the handle, keeps the result there (like a pymeshlab filter applied
to the current mesh) and also returns the per-face labels (like a scipy function returns its
result), so both ``labels = mesh.fiedler_segment(k=4)`` and
``mesh.fiedler_segment(k=4); mesh.labels(per="vertex")`` work. Every number comes from the C
API; nothing is computed here.
"""

from __future__ import annotations

import ctypes
import operator
import threading
import warnings as _warnings
import weakref
from ctypes import POINTER, byref, c_double, c_size_t, c_uint32, c_void_p
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any, Literal, Mapping, Optional, Tuple

import numpy as np

from . import errors as _errors
from ._library import (
    PROGRESS_FN,
    BoundariesStruct,
    RemeshParams,
    SegmentMeshStruct,
    FiedlerParams,
    FiedlerPeaksStruct,
    FiedlerProfileStruct,
    GcfParams,
    GcfSpectrumStruct,
    QualityStruct,
    MeshStatsStruct,
    lib,
)
from ._progress import LongCall, ProgressArg
from .errors import BusyError, GcfsegWarning, check, error_for_status, last_error_message

__all__ = [
    "Mesh",
    "MeshInfo",
    "FiedlerProfile",
    "SegmentMesh",
    "Boundary",
    "FIEDLER_DEFAULTS",
    "GCF_DEFAULTS",
    "INITIAL_METRICS",
    "METRIC_MODES",
    "NO_LABEL",
    "WEIGHTS",
    "FILTERS",
]

#: ``GCFSEG_NO_LABEL``: the label of vertices no face references.
NO_LABEL: int = 0xFFFFFFFF
_UINT32_MAX = 0xFFFFFFFF
_UINT64_MAX = 0xFFFFFFFFFFFFFFFF

#: ``weights=`` names and their ``gcfseg_weights`` values. ``"gcf"``: the GCF affinity on the
#: mesh's edges, which needs the GCF metric first (:meth:`Mesh.compute_gcf_metric` or
#: :meth:`Mesh.gcf_segment`; NotReadyError otherwise).
WEIGHTS: Mapping[str, int] = MappingProxyType({"unit": 0, "cotangent": 1, "gcf": 2})
#: ``filter=`` names and their ``gcfseg_profile_filter`` values.
FILTERS: Mapping[str, int] = MappingProxyType(
    {"absolute_then_average": 0, "average_then_absolute": 1})
_ELEMENTS = {"vertex": 1, "face": 2}

WeightsName = Literal["unit", "cotangent", "gcf"]
FilterName = Literal["absolute_then_average", "average_then_absolute"]
Element = Literal["vertex", "face"]


def _read_default_params() -> Tuple[FiedlerParams, int]:
    """``gcfseg_fiedler_params_default`` into our struct; also the library's struct size.

    The C function writes its whole struct whatever the caller's size, so it gets a buffer
    larger than ours (a newer library may have appended fields); we keep our prefix.
    """
    ours = ctypes.sizeof(FiedlerParams)
    buf = ctypes.create_string_buffer(max(4 * ours, 1024))
    check(lib.gcfseg_fiedler_params_default(buf))
    params = FiedlerParams.from_buffer_copy(buf.raw[:ours])
    library_size = int(params.struct_size)
    params.struct_size = min(library_size, ours)
    return params, library_size


_DEFAULT_PARAMS, _LIBRARY_PARAMS_SIZE = _read_default_params()


def _name_of(table: Mapping[str, int], code: int) -> str:
    for name, value in table.items():
        if value == code:
            return name
    raise RuntimeError(f"the library's default value {code} is not one this binding knows")


#: The C defaults of :meth:`Mesh.fiedler_segment`, read from ``gcfseg_fiedler_params_default``
#: when the package is imported (they are the signature's defaults too).
FIEDLER_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "k": int(_DEFAULT_PARAMS.k),
    "window": float(_DEFAULT_PARAMS.window),
    "weights": _name_of(WEIGHTS, _DEFAULT_PARAMS.weights),
    "thresholds": None,
    "split_connected": bool(_DEFAULT_PARAMS.split_connected),
    "filter": _name_of(FILTERS, _DEFAULT_PARAMS.filter),
})
_D = FIEDLER_DEFAULTS

#: ``initial_metric=`` names and their ``gcfseg_initial_metric`` values.
INITIAL_METRICS: Mapping[str, int] = MappingProxyType(
    {"heat": 0, "dijkstra": 1, "euclidean": 2, "gps": 3})
#: ``mode=`` names and their ``gcfseg_metric_mode`` values.
METRIC_MODES: Mapping[str, int] = MappingProxyType({"auto": 0, "exact": 1, "landmark": 2})

InitialMetricName = Literal["heat", "dijkstra", "euclidean", "gps"]
MetricModeName = Literal["auto", "exact", "landmark"]


def _read_default_gcf_params() -> GcfParams:
    """``gcfseg_gcf_params_default_sized`` with our sizeof: never overrun by a newer library;
    an older one fills less and says so in ``struct_size``."""
    params = GcfParams()
    check(lib.gcfseg_gcf_params_default_sized(byref(params), ctypes.sizeof(GcfParams)))
    return params


_DEFAULT_GCF_PARAMS = _read_default_gcf_params()

#: The C defaults of the GCF methods, read from ``gcfseg_gcf_params_default_sized`` when the
#: package is imported (they are the signatures' defaults too). ``landmarks``, ``dims``,
#: ``threads`` and ``flow_vertices`` of 0 mean the library's choice (64 landmarks, dims = k,
#: all cores, flows on a 4000-vertex proxy of larger components in landmark mode).
GCF_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "k": int(_DEFAULT_GCF_PARAMS.k),
    "initial_metric": _name_of(INITIAL_METRICS, _DEFAULT_GCF_PARAMS.initial_metric),
    "mode": _name_of(METRIC_MODES, _DEFAULT_GCF_PARAMS.mode),
    "landmarks": int(_DEFAULT_GCF_PARAMS.landmarks),
    "iterations": int(_DEFAULT_GCF_PARAMS.iterations),
    "threads": int(_DEFAULT_GCF_PARAMS.threads),
    "dims": int(_DEFAULT_GCF_PARAMS.dims),
    "restarts": int(_DEFAULT_GCF_PARAMS.restarts),
    "split_connected": bool(_DEFAULT_GCF_PARAMS.split_connected),
    "time_step": float(_DEFAULT_GCF_PARAMS.time_step),
    "tolerance": float(_DEFAULT_GCF_PARAMS.tolerance),
    "feature_weight": float(_DEFAULT_GCF_PARAMS.feature_weight),
    "sigma": float(_DEFAULT_GCF_PARAMS.sigma),
    "seed": int(_DEFAULT_GCF_PARAMS.seed),
    "flow_vertices": int(_DEFAULT_GCF_PARAMS.flow_vertices),
})
_G = GCF_DEFAULTS

#: ``flow_vertices`` that runs landmark flows on the mesh itself, never on a proxy.
FLOW_FULL_RESOLUTION = _UINT32_MAX

_GCF_UINT32 = ("k", "landmarks", "iterations", "threads", "dims", "restarts", "flow_vertices")
_GCF_FLOAT = ("time_step", "tolerance", "feature_weight", "sigma")


def _gcf_params(**kwargs: Any) -> GcfParams:
    """The defaults with the given fields changed (names to enum values; ranges of the C
    types checked here, everything else by the library)."""
    p = GcfParams.from_buffer_copy(_DEFAULT_GCF_PARAMS)
    for name, value in kwargs.items():
        if name in _GCF_UINT32:
            setattr(p, name, _as_uint(value, name, _UINT32_MAX))
        elif name in _GCF_FLOAT:
            setattr(p, name, float(value))
        elif name == "seed":
            p.seed = _as_uint(value, "seed", _UINT64_MAX)
        elif name == "split_connected":
            p.split_connected = 1 if value else 0
        elif name == "initial_metric":
            p.initial_metric = _choice(INITIAL_METRICS, value, "initial_metric")
        elif name == "mode":
            p.mode = _choice(METRIC_MODES, value, "mode")
        else:  # pragma: no cover - a bug of this module
            raise TypeError(f"unknown GCF parameter {name}")
    # An older library with a shorter struct would ignore the fields past its size.
    for name, *_ in GcfParams._fields_:
        end = getattr(GcfParams, name).offset + getattr(GcfParams, name).size
        if end > _DEFAULT_GCF_PARAMS.struct_size and getattr(p, name) != getattr(
                _DEFAULT_GCF_PARAMS, name):
            raise ValueError(f"{name}: the loaded libgcfseg is too old for this parameter")
    return p


@dataclass(frozen=True)
class MeshInfo:
    """What a mesh is made of (``gcfseg_mesh_stats``), as counted when the handle was made."""

    n_vertices: int
    n_faces: int
    #: Unique undirected edges (edges of repeated-index faces excluded).
    n_edges: int
    #: Connected components of the referenced vertices.
    n_components: int
    #: Edges with exactly one incident face.
    n_boundary_edges: int
    #: Edges with three or more incident faces.
    n_nonmanifold_edges: int
    #: Vertices whose incident faces form more than one fan.
    n_nonmanifold_vertices: int
    #: Faces with a repeated index or (numerically) zero area.
    n_degenerate_faces: int
    #: Faces with the same vertex set as an earlier face.
    n_duplicate_faces: int
    #: Vertices no face references (they get ``NO_LABEL``).
    n_unreferenced_vertices: int
    surface_area: float
    #: Diagonal of the bounding box of the referenced vertices.
    bbox_diagonal: float


@dataclass(frozen=True)
class FiedlerProfile:
    """The Fiedler profile of one component of the last segmentation (the paper's Fig. 8).

    ``vertices[i]`` is the global id of the vertex with the i-th smallest Fiedler value
    ``sorted[i]``; ``second_diff`` the absolute second differences, ``filtered`` their
    low-passed version the cuts are chosen on; ``cut_positions`` index these arrays and
    ``thresholds`` are the Fiedler values cut at. ``window`` is in vertices.
    """

    component: int
    vertices: np.ndarray
    sorted: np.ndarray
    second_diff: np.ndarray
    filtered: np.ndarray
    cut_positions: np.ndarray
    thresholds: np.ndarray
    lambda2: float
    lambda3: float
    multiplicity: int
    window: int

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def n_cuts(self) -> int:
        return int(self.cut_positions.shape[0])


@dataclass(frozen=True)
class SegmentMesh:
    """One segment as a mesh of its own (:meth:`Mesh.segment_mesh`).

    ``vertices`` (``(n, 3)`` float64) and ``faces`` (``(m, 3)`` uint32, indexing ``vertices``)
    form the segment's mesh; ``vertex_ids[i]`` is local vertex ``i``'s index in the whole mesh,
    ``face_ids[j]`` local face ``j``'s, so ``vertex_ids[faces]`` are the whole mesh's
    ``faces[face_ids]`` exactly.
    """

    segment: int
    vertices: np.ndarray
    faces: np.ndarray
    vertex_ids: np.ndarray
    face_ids: np.ndarray


@dataclass(frozen=True)
class Boundary:
    """One cut curve between segments ``labels[0] < labels[1]`` (:meth:`Mesh.boundaries`).

    ``vertex_ids`` are mesh vertices along the curve, joined by mesh edges; ``points`` their
    positions. A closed curve does not repeat its first point. The first edge follows the
    winding of its face in segment ``labels[0]`` (that segment is on the left, seen from
    outside an outward-oriented mesh).
    """

    labels: Tuple[int, int]
    closed: bool
    vertex_ids: np.ndarray
    points: np.ndarray


@dataclass(frozen=True)
class Quality:
    """The Princeton Segmentation Benchmark's measures between two face labelings
    (``gcfseg_quality``): ``a`` the segmentation under test, ``b`` the reference. All are 0
    for identical labelings; only the missing and false-alarm rates depend on the order."""

    #: 1 - Rand Index over face pairs, counted by faces, in [0, 1].
    rand_index_error: float
    #: (missing_rate + false_alarm_rate) / 2, by face area.
    hamming_distance: float
    #: Rm: raised by over-segmenting ``a``.
    missing_rate: float
    #: Rf: raised by under-segmenting ``a``.
    false_alarm_rate: float
    #: Global and Local Consistency Error, counted by faces.
    gce: float
    lce: float
    #: Pooled mean graph-geodesic distance between the two cut sets over ``average_radius``
    #: (0 without cuts, inf when a cut cannot reach the other labeling's).
    cut_discrepancy: float
    average_radius: float
    n_segments_a: int
    n_segments_b: int
    n_cut_vertices_a: int
    n_cut_vertices_b: int


@dataclass(frozen=True)
class FiedlerPeaks:
    """The counts and ranked candidate cuts of one component's Fiedler profile
    (``gcfseg_get_fiedler_peaks``): ``automatic_k`` is, after ``fiedler_segment(k=0)``, the
    segments the automatic count left (15 bands merged across boundaries that are not concave
    creases; 0 after a given k or thresholds). ``positions`` index the profile's sorted
    arrays, ``prominences`` are non-increasing; the paper's peak rule cuts at every peak
    before the largest ratio ``prominences[i] / prominences[i + 1]`` among the peaks of
    prominence ``>= floor_ratio * level``, when that ratio is ``>= gap_ratio``, and gives
    ``peak_rule_k`` segments, whatever k was given."""

    component: int
    positions: np.ndarray
    prominences: np.ndarray
    level: float
    floor_ratio: float
    gap_ratio: float
    automatic_k: int
    peak_rule_k: int


@dataclass(frozen=True)
class GcfSpectrum:
    """The evidence behind the k of one component of the last GCF segmentation
    (``gcfseg_get_gcf_spectrum``): the largest ``eigenvalues`` of its N (largest first) and the
    ``gaps`` after each, ``logit(ev[i]) - logit(ev[i + 1])`` with ``logit x = ln(x / (1 - x))``,
    eigenvalues clamped to ``[epsilon, 1 - epsilon]`` and 0 past the last one. ``eigengap_k``
    is the k in ``2 .. max_k`` with the largest ``gaps[k - 1]`` (at most ``n_vertices``),
    whatever k the segmentation used. ``automatic_k`` is, after ``gcf_segment(k=0)``, the
    segments the automatic count left this component (k-means into 15, then merged across
    boundaries that are not concave creases; docs/methods.md), 0 after a given k; ``k`` is the
    number of clusters k-means was asked for on this component."""

    component: int
    n_vertices: int
    eigenvalues: np.ndarray
    gaps: np.ndarray
    automatic_k: int
    k: int
    max_k: int
    epsilon: float
    eigengap_k: int


def _as_uint(value: Any, name: str, maximum: int) -> int:
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer, not {type(value).__name__}") from None
    if not 0 <= v <= maximum:
        raise ValueError(f"{name} = {v} is out of range: it must be in [0, {maximum}]")
    return v


def _choice(table: Mapping[str, int], value: str, name: str) -> int:
    try:
        return table[value]
    except (KeyError, TypeError):
        raise ValueError(f"{name}={value!r}: use one of {', '.join(map(repr, table))}") from None


def _vertices_array(vertices: Any) -> np.ndarray:
    v = np.asarray(vertices)
    if v.dtype == object:
        v = np.asarray(vertices, dtype=np.float64)
    if not (np.issubdtype(v.dtype, np.integer) or np.issubdtype(v.dtype, np.floating)):
        raise ValueError(f"vertices must be an array of integers or floats, not {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3), got {v.shape}")
    out = np.array(v, dtype=np.float64, order="C", copy=True)
    out.flags.writeable = False
    return out


def _faces_array(faces: Any) -> np.ndarray:
    f = np.asarray(faces)
    if f.dtype == object:
        f = np.asarray(faces, dtype=np.int64)
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must have shape (m, 3) (triangles), got {f.shape}")
    if np.issubdtype(f.dtype, np.floating):
        if not np.all(np.isfinite(f)) or np.any(f != np.floor(f)):
            bad = int(np.argmax(~np.isfinite(f).all(axis=1) | (f != np.floor(f)).any(axis=1)))
            raise ValueError(f"faces must hold integer indices; face {bad} is {f[bad].tolist()}")
    elif not np.issubdtype(f.dtype, np.integer):
        raise ValueError(f"faces must be an array of integers, not {f.dtype}")
    if f.size:
        lo, hi = f.min(), f.max()
        if lo < 0 or hi > _UINT32_MAX:
            bad_mask = (f < 0) | (f > _UINT32_MAX)
            bad = int(np.argmax(bad_mask.any(axis=1)))
            raise ValueError(f"face {bad} has index {f[bad].tolist()}: indices must be in "
                             f"[0, {_UINT32_MAX}]")
    out = np.array(f, dtype=np.uint32, order="C", copy=True)
    out.flags.writeable = False
    return out


def _ptr(array: np.ndarray, ctype):
    return array.ctypes.data_as(POINTER(ctype))


class Mesh:
    """A triangle mesh handle of the gcfseg library.

    Args:
        vertices: ``(n, 3)`` array-like of any integer or float dtype (converted once to a
            C-contiguous float64 copy).
        faces: ``(m, 3)`` array-like of vertex indices, any integer dtype (or floats holding
            integers), converted once to a C-contiguous uint32 copy.

    Raises:
        ValueError: wrong shape or dtype, negative or too large indices.
        InvalidMeshError: what the library refuses (no vertex or face, a non-finite
            coordinate, an index out of range), with its message naming the element.

    The library copies the arrays; the copies kept here (:attr:`vertices`, :attr:`faces`) are
    read-only and serve the adapters and plots. A mesh may be used from any thread; different
    meshes run in parallel (the GIL is released during every C call); a second call on a mesh
    that is busy raises :class:`BusyError`. ``with Mesh(...) as m:`` frees the handle at the
    end, as does :meth:`close` or garbage collection.
    """

    def __init__(self, vertices: Any, faces: Any):
        self._vertices = _vertices_array(vertices)
        self._faces = _faces_array(faces)
        handle = c_void_p()
        check(lib.gcfseg_mesh_new(
            _ptr(self._vertices, c_double), self._vertices.shape[0],
            _ptr(self._faces, c_uint32), self._faces.shape[0], byref(handle)))
        self._handle: Optional[int] = handle.value
        self._finalizer = weakref.finalize(self, lib.gcfseg_mesh_free, handle.value)
        self._guard = threading.Lock()
        self._inflight = 0
        self._installed_callback = None  # keeps the handle's C callback object alive

    # -- lifetime -----------------------------------------------------------------------------
    def close(self) -> None:
        """Frees the C handle now (idempotent). Later calls raise :class:`NullPointerError`."""
        with self._guard:
            if self._inflight:
                raise BusyError(9, "close(): another call is running on this mesh")
            self._handle = None
            self._finalizer()

    @property
    def closed(self) -> bool:
        return self._handle is None

    def __enter__(self) -> "Mesh":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _enter(self) -> Optional[int]:
        with self._guard:
            self._inflight += 1
            return self._handle

    def _leave(self) -> None:
        with self._guard:
            self._inflight -= 1

    def _check(self, status: int, message: Optional[str] = None) -> None:
        if status == 0:
            return
        if message is None:
            message = last_error_message()
        if status == _errors.NullPointerError.STATUS and self._handle is None:
            message = f"{message} (this gcfseg.Mesh was closed)"
        raise error_for_status(status, message)

    def _call(self, fn, *args) -> None:
        """A short C call on the handle (no progress); raises on failure."""
        h = self._enter()
        try:
            status = fn(h, *args)
            self._check(status)
        finally:
            self._leave()

    def _read_sized(self, fn, args: tuple, struct_type, groups, what: str):
        """Calls a size-then-fill getter of the C API twice: first for its counts, then with
        arrays of those sizes. ``groups``: per count, ``(count field, capacity field,
        [(pointer field, dtype, ctypes type, columns), ...])``. Returns the filled struct and
        the arrays by pointer field. Raises :class:`BusyError` when a count changed between
        the calls (another thread segmented this mesh)."""
        p = struct_type()
        p.struct_size = ctypes.sizeof(struct_type)
        self._call(fn, *args, byref(p))  # sizes first
        counts = {count: int(getattr(p, count)) for count, _, _ in groups}
        arrays = {}
        for count, capacity, fields in groups:
            n = counts[count]
            setattr(p, capacity, n)
            for name, dtype, ctype, columns in fields:
                a = np.empty((n, columns) if columns > 1 else n, dtype=dtype)
                arrays[name] = a
                setattr(p, name, _ptr(a, ctype))
        self._call(fn, *args, byref(p))
        if any(int(getattr(p, count)) != n for count, n in counts.items()):
            raise BusyError(9, f"the segmentation changed while {what} "
                               "(another thread segmented this mesh)")
        return p, arrays

    def _long_call(self, fn, args: tuple, progress: ProgressArg, desc: str) -> None:
        """A long C call with progress, cancellation and Ctrl-C (see ``_progress``)."""
        h = self._enter()
        try:
            with LongCall(progress, desc) as call:
                self._check(lib.gcfseg_mesh_set_progress(h, call.c_callback, None))
                self._installed_callback = call.c_callback
                try:
                    status = fn(h, *args)
                    message = last_error_message() if status else ""
                finally:
                    # Best effort: BUSY here means another thread already took the handle
                    # and installed its own callback.
                    lib.gcfseg_mesh_set_progress(h, PROGRESS_FN(), None)  # NULL
            if call.error is not None or call.interrupted:
                cause = error_for_status(status, message) if status else None
                call.raise_pending(cause)
            self._check(status, message)
        finally:
            self._leave()

    def _segmentation_call(self, fn, args: tuple, progress: ProgressArg, desc: str) -> None:
        """A segmentation: :meth:`_long_call`, then each of its warnings issued as a
        :class:`GcfsegWarning` pointing at the caller of the public method."""
        self._long_call(fn, args, progress, desc)
        for text in self.warnings:
            # 1: here, 2: the public segmentation method, 3: its caller.
            _warnings.warn(text, GcfsegWarning, stacklevel=3)

    @property
    def warnings(self) -> "list[str]":
        """The warnings of the last segmentation call on this mesh (``gcfseg_warning_count``,
        ``gcfseg_get_warning``): empty when it did as asked, and after a failed call. A k
        above what the mesh allows is not an error: the mesh is segmented with the most
        segments it allows and a warning such as ``"k = 200 is more than the mesh allows:
        ...; segmented with k = 12"`` says so (also issued as a :class:`GcfsegWarning` by the
        segmentation method). Other calls leave the list as it is."""
        h = self._enter()
        try:
            count = c_size_t()
            self._check(lib.gcfseg_warning_count(h, byref(count)))
            out = []
            for i in range(int(count.value)):
                needed = lib.gcfseg_get_warning(h, i, None, 0)
                if needed == 0:  # another thread's segmentation replaced them
                    break
                buf = ctypes.create_string_buffer(needed + 1)
                lib.gcfseg_get_warning(h, i, buf, len(buf))
                out.append(buf.value.decode("utf-8", "replace"))
            return out
        finally:
            self._leave()

    # -- the mesh -----------------------------------------------------------------------------
    @property
    def vertices(self) -> np.ndarray:
        """The ``(n, 3)`` float64 vertex positions (read-only copy)."""
        return self._vertices

    @property
    def faces(self) -> np.ndarray:
        """The ``(m, 3)`` uint32 triangles (read-only copy)."""
        return self._faces

    @property
    def n_vertices(self) -> int:
        return int(self._vertices.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self._faces.shape[0])

    def info(self) -> MeshInfo:
        """Counts of the mesh's elements (``gcfseg_mesh_info``) as a :class:`MeshInfo`."""
        stats = MeshStatsStruct()
        stats.struct_size = ctypes.sizeof(MeshStatsStruct)
        self._call(lib.gcfseg_mesh_info, byref(stats))
        values = {f.name: getattr(stats, f.name) for f in fields(MeshInfo)}
        return MeshInfo(**values)

    def set_memory_limit(self, bytes: int) -> None:
        """Bounds the memory of one computation on this mesh, in bytes (``0`` restores the
        library's default, 4 GiB); work that would need more raises :class:`TooLargeError`
        before allocating."""
        self._call(lib.gcfseg_mesh_set_memory_limit, _as_uint(bytes, "bytes", _UINT64_MAX))

    # -- Fiedler segmentation -----------------------------------------------------------------
    def _params(self, k, window, weights, thresholds, split_connected, filter):
        p = FiedlerParams.from_buffer_copy(_DEFAULT_PARAMS)
        p.k = _as_uint(k, "k", _UINT32_MAX)
        p.window = float(window)
        p.weights = _choice(WEIGHTS, weights, "weights")
        p.filter = _choice(FILTERS, filter, "filter")
        p.split_connected = 1 if split_connected else 0
        keep = None
        if thresholds is not None:
            keep = np.array(thresholds, dtype=np.float64, order="C", copy=True).reshape(-1)
            if keep.size:
                p.thresholds = _ptr(keep, c_double)
                p.n_thresholds = keep.size
        # An older library with a shorter struct would ignore the fields past its size.
        for name, *_ in FiedlerParams._fields_:
            end = getattr(FiedlerParams, name).offset + getattr(FiedlerParams, name).size
            if end > _LIBRARY_PARAMS_SIZE and getattr(p, name) != getattr(_DEFAULT_PARAMS, name):
                raise ValueError(f"{name}: the loaded libgcfseg is too old for this parameter")
        return p, keep

    def fiedler_segment(
        self,
        k: int = _D["k"],
        *,
        window: float = _D["window"],
        weights: WeightsName = _D["weights"],
        thresholds: Optional[Any] = None,
        split_connected: bool = _D["split_connected"],
        filter: FilterName = _D["filter"],
        progress: ProgressArg = None,
    ) -> np.ndarray:
        """Segments the mesh by its Fiedler vector (``gcfseg_fiedler_segment``).

        Each connected component is cut into ``k`` bands by isolines of its Fiedler vector at
        the peaks of the filtered second differences of the sorted vector (or at
        ``thresholds``). The result replaces that of any earlier call and is kept on the
        mesh (:meth:`labels`, :attr:`segment_count`, :meth:`fiedler_vector`,
        :meth:`fiedler_profile`); on failure the earlier results are kept. The defaults are
        the C defaults (:data:`FIEDLER_DEFAULTS`).

        Args:
            k: segments per connected component; 0 chooses it per component: 15 bands,
                merged across boundaries that are not concave creases (the evidence:
                :meth:`fiedler_peaks`); ignored when ``thresholds`` is given.
            window: moving-average window as a fraction of the component's vertex count, in
                (0, 1); also the least fraction of vertices per band.
            weights: ``"unit"`` (the paper's topology-only Laplacian), ``"cotangent"``
                (cotangent weights with lumped mass) or ``"gcf"`` (the GCF affinity on the
                edges; needs :meth:`compute_gcf_metric` or :meth:`gcf_segment` first).
            thresholds: interactive mode: strictly increasing Fiedler values to cut at, for
                every component (None or empty: choose ``k - 1`` cuts).
            split_connected: split every segment into edge-connected pieces.
            filter: ``"absolute_then_average"`` (the paper) or ``"average_then_absolute"``.
            progress: None; a callable ``(fraction, stage) -> bool | None`` (``False``
                cancels: :class:`CancelledError`); ``True`` or ``"tqdm"`` for a tqdm bar.
                Ctrl-C during the call (main thread) cancels it and raises
                :class:`KeyboardInterrupt`; the mesh stays usable.

        Returns:
            The per-face labels, uint32 array of shape ``(n_faces,)`` (as :meth:`labels`).

        Warns:
            GcfsegWarning: k above what the mesh allows (the vertex count, the separated
                maxima of a component's filtered profile): segmented with the most it allows
                (the text is also in :attr:`warnings`).

        Raises:
            InvalidArgumentError: window outside (0, 1), bad thresholds.
            NotReadyError: ``weights="gcf"`` without a GCF metric on the mesh.
            TooLargeError, NumericalFailureError, CancelledError, BusyError: see their docs.
        """
        params, keep = self._params(k, window, weights, thresholds, split_connected, filter)
        self._segmentation_call(lib.gcfseg_fiedler_segment, (byref(params),), progress,
                                "fiedler_segment")
        del keep
        return self.labels("face")

    def refine(
        self,
        segment: int,
        k: int = 2,
        *,
        window: float = _D["window"],
        weights: WeightsName = _D["weights"],
        thresholds: Optional[Any] = None,
        split_connected: bool = _D["split_connected"],
        filter: FilterName = _D["filter"],
        progress: ProgressArg = None,
    ) -> np.ndarray:
        """Divide and conquer: cuts segment ``segment`` again (``gcfseg_fiedler_refine``).

        The Fiedler vector of that segment's faces alone is cut into ``k`` pieces (default 2:
        a bisection) or at ``thresholds``. Piece 0 keeps the id ``segment``, the others get
        new ids after the existing ones; other labels stay. :meth:`fiedler_vector` and
        :meth:`fiedler_profile` then describe the refined segment (NaN elsewhere). Other
        arguments as in :meth:`fiedler_segment`.

        Returns:
            The per-face labels after the refinement.

        Raises:
            NotReadyError: no segmentation yet. InvalidArgumentError: no such segment, or as
            in :meth:`fiedler_segment`.

        A ``k`` above what the segment allows is clamped with a :class:`GcfsegWarning`
        ("refining segment <s>: k = ..."), as in :meth:`fiedler_segment`.
        """
        seg = _as_uint(segment, "segment", _UINT32_MAX)
        params, keep = self._params(k, window, weights, thresholds, split_connected, filter)
        self._segmentation_call(lib.gcfseg_fiedler_refine, (seg, byref(params)), progress,
                                "refine")
        del keep
        return self.labels("face")

    @property
    def segment_count(self) -> int:
        """Number of segments of the last segmentation (labels run from 0 to count - 1).

        Raises :class:`NotReadyError` before a segmentation."""
        out = c_size_t()
        self._call(lib.gcfseg_segment_count, byref(out))
        return int(out.value)

    def labels(self, per: Element = "face") -> np.ndarray:
        """Labels of the last segmentation: ``per="face"`` (shape ``(n_faces,)``) or
        ``per="vertex"`` (shape ``(n_vertices,)``; unreferenced vertices get
        :data:`NO_LABEL`), as uint32. Raises :class:`NotReadyError` before a segmentation."""
        element = _choice(_ELEMENTS, per, "per")
        n = self.n_faces if element == 2 else self.n_vertices
        out = np.empty(n, dtype=np.uint32)
        self._call(lib.gcfseg_get_labels, element, _ptr(out, c_uint32), n)
        return out

    def fiedler_vector(self) -> np.ndarray:
        """The Fiedler value of every vertex from the last segmentation (per component,
        M-normalised), float64 of shape ``(n_vertices,)``; NaN where it was not computed
        (unreferenced vertices; after :meth:`refine`, vertices outside the refined segment)."""
        out = np.empty(self.n_vertices, dtype=np.float64)
        self._call(lib.gcfseg_get_fiedler_vector, _ptr(out, c_double), out.shape[0])
        return out

    @property
    def fiedler_component_count(self) -> int:
        """Connected components the last segmentation (or refinement) worked on: the valid
        ``component`` arguments of :meth:`fiedler_profile` are ``range(this)``."""
        out = c_size_t()
        self._call(lib.gcfseg_fiedler_component_count, byref(out))
        return int(out.value)

    def fiedler_profile(self, component: int = 0) -> FiedlerProfile:
        """The Fiedler profile of one component of the last segmentation (the paper's Fig. 8):
        see :class:`FiedlerProfile` and :func:`gcfseg.plot.plot_fiedler_profile`.

        Raises :class:`NotReadyError` before a segmentation, :class:`InvalidArgumentError`
        for a component that does not exist."""
        c = _as_uint(component, "component", 2**63 - 1)
        p, a = self._read_sized(
            lib.gcfseg_get_fiedler_profile, (c,), FiedlerProfileStruct,
            [("n_vertices", "capacity", [("vertices", np.uint32, c_uint32, 1),
                                         ("sorted", np.float64, c_double, 1),
                                         ("second_diff", np.float64, c_double, 1),
                                         ("filtered", np.float64, c_double, 1)]),
             ("n_cuts", "cut_capacity", [("cut_positions", np.uint32, c_uint32, 1),
                                         ("thresholds", np.float64, c_double, 1)])],
            "its profile was read")
        vertices, sorted_, second, filtered = (a["vertices"], a["sorted"], a["second_diff"],
                                               a["filtered"])
        cut_positions, thresholds = a["cut_positions"], a["thresholds"]
        for a in (vertices, sorted_, second, filtered, cut_positions, thresholds):
            a.flags.writeable = False
        return FiedlerProfile(
            component=c, vertices=vertices, sorted=sorted_, second_diff=second,
            filtered=filtered, cut_positions=cut_positions, thresholds=thresholds,
            lambda2=float(p.lambda2), lambda3=float(p.lambda3),
            multiplicity=int(p.multiplicity), window=int(p.window))

    # -- isotropic remeshing ----------------------------------------------------------------
    @staticmethod
    def _remesh_params(target_edge_length, iterations, feature_angle_deg) -> RemeshParams:
        p = RemeshParams()
        check(lib.gcfseg_remesh_params_default_sized(byref(p), ctypes.sizeof(RemeshParams)))
        p.target_edge_length = float(target_edge_length)
        p.iterations = _as_uint(iterations, "iterations", _UINT32_MAX)
        p.feature_angle_deg = float(feature_angle_deg)
        return p

    def isotropic_remesh(self, target_edge_length: float = 0.0, *, iterations: int = 10,
                         feature_angle_deg: float = 30.0,
                         progress: ProgressArg = None) -> "Mesh":
        """A new :class:`Mesh`, this one remeshed isotropically (``gcfseg_isotropic_remesh``):
        edges near ``target_edge_length`` (0: that of an equilateral mesh of this area and
        vertex count, at most 2 % of the bounding-box diagonal), valences near 6, vertices on
        this surface; edges sharper than ``feature_angle_deg``, borders and non-manifold
        edges kept in place. ``progress`` as in :meth:`fiedler_segment` (stages ``remesh``,
        then per round ``remesh-split``, ``remesh-collapse``, ``remesh-flip``,
        ``remesh-relax``, ``remesh-project``); a cancel raises :class:`CancelledError`, this
        mesh unchanged. :class:`TooLargeError` when the result would need more than the memory
        limit (about 200 bytes per face)."""
        p = self._remesh_params(target_edge_length, iterations, feature_angle_deg)
        out = c_void_p()
        self._long_call(lib.gcfseg_isotropic_remesh, (byref(p), byref(out)), progress,
                        "isotropic_remesh")
        try:
            stats = MeshStatsStruct()
            stats.struct_size = ctypes.sizeof(MeshStatsStruct)
            check(lib.gcfseg_mesh_info(out, byref(stats)))
            nv, nf = int(stats.n_vertices), int(stats.n_faces)
            vertices = np.empty((nv, 3), dtype=np.float64)
            faces = np.empty((nf, 3), dtype=np.uint32)
            check(lib.gcfseg_mesh_get_geometry(out, _ptr(vertices, c_double), 3 * nv,
                                               _ptr(faces, c_uint32), 3 * nf))
        finally:
            lib.gcfseg_mesh_free(out)
        return Mesh(vertices, faces)

    def fiedler_segment_homogenised(
        self,
        k: int = _D["k"],
        *,
        window: float = _D["window"],
        weights: WeightsName = _D["weights"],
        thresholds: Optional[Any] = None,
        split_connected: bool = _D["split_connected"],
        filter: FilterName = _D["filter"],
        target_edge_length: float = 0.0,
        iterations: int = 10,
        feature_angle_deg: float = 30.0,
        progress: ProgressArg = None,
    ) -> np.ndarray:
        """:meth:`fiedler_segment` of the isotropically remeshed mesh (see
        :meth:`isotropic_remesh` for the remeshing keywords), with the labels carried back to
        this mesh (``gcfseg_fiedler_segment_homogenised``): a face takes the label of the
        remeshed face nearest its centroid, a vertex that of the remeshed face nearest it.
        :meth:`fiedler_vector` is then interpolated from the remeshed mesh; there is no
        profile (:attr:`fiedler_component_count` is 0). ``progress`` reports the remesher's
        stages, then the segmentation's and ``transfer labels``. Returns the per-face labels."""
        params, keep = self._params(k, window, weights, thresholds, split_connected, filter)
        rp = self._remesh_params(target_edge_length, iterations, feature_angle_deg)
        self._segmentation_call(lib.gcfseg_fiedler_segment_homogenised,
                                (byref(params), byref(rp)), progress,
                                "fiedler_segment_homogenised")
        del keep
        return self.labels("face")

    def gcf_segment_homogenised(
        self,
        k: int = _G["k"],
        *,
        initial_metric: InitialMetricName = _G["initial_metric"],
        mode: MetricModeName = _G["mode"],
        landmarks: int = _G["landmarks"],
        flow_vertices: int = _G["flow_vertices"],
        iterations: int = _G["iterations"],
        time_step: float = _G["time_step"],
        tolerance: float = _G["tolerance"],
        feature_weight: float = _G["feature_weight"],
        sigma: float = _G["sigma"],
        dims: int = _G["dims"],
        restarts: int = _G["restarts"],
        seed: int = _G["seed"],
        split_connected: bool = _G["split_connected"],
        threads: int = _G["threads"],
        target_edge_length: float = 0.0,
        remesh_iterations: int = 10,
        feature_angle_deg: float = 30.0,
        progress: ProgressArg = None,
    ) -> np.ndarray:
        """:meth:`gcf_segment` of the isotropically remeshed mesh, with the labels carried back
        to this mesh by the rule of :meth:`fiedler_segment_homogenised`
        (``gcfseg_gcf_segment_homogenised``). The GCF keywords are :meth:`gcf_segment`'s
        (``iterations`` are flow steps); the remeshing ones are :meth:`isotropic_remesh`'s,
        its rounds named ``remesh_iterations`` here. The metric belongs to the remeshed mesh
        and is not kept: a metric this mesh already holds stays as it was, and without one
        ``fiedler_segment(weights="gcf")`` raises :class:`NotReadyError` afterwards; the
        Fiedler getters raise it too (a GCF result). ``progress``: the remesher's stages, the
        metric's, then ``transfer labels``. Returns the per-face labels.

        Warns:
            GcfsegWarning: ``k`` above what the remeshed mesh allows (segmented with the most
                it allows; the text is also in :attr:`warnings`).

        Raises:
            InvalidArgumentError: a bad GCF or remeshing value (checked before remeshing).
            TooLargeError, CancelledError,
            BusyError, NumericalFailureError: see their docs.
        """
        params = _gcf_params(k=k, initial_metric=initial_metric, mode=mode, landmarks=landmarks,
                             flow_vertices=flow_vertices, iterations=iterations, time_step=time_step, tolerance=tolerance,
                             feature_weight=feature_weight, sigma=sigma, dims=dims,
                             restarts=restarts, seed=seed, split_connected=split_connected,
                             threads=threads)
        rp = self._remesh_params(target_edge_length, remesh_iterations, feature_angle_deg)
        self._segmentation_call(lib.gcfseg_gcf_segment_homogenised,
                                (byref(params), byref(rp)), progress,
                                "gcf_segment_homogenised")
        return self.labels("face")

    # -- segment export ---------------------------------------------------------------------
    def segment_mesh(self, segment: int) -> "SegmentMesh":
        """Segment ``segment`` of the last segmentation as a mesh of its own
        (``gcfseg_get_segment_mesh``): the faces with that label in increasing face order,
        re-indexed onto the vertices they use (in increasing vertex order; a vertex on a cut
        is in every segment with a face around it). See :class:`SegmentMesh`.

        Raises :class:`NotReadyError` before a segmentation, :class:`InvalidArgumentError`
        for a segment that does not exist."""
        s = _as_uint(segment, "segment", _UINT32_MAX)
        _, a = self._read_sized(
            lib.gcfseg_get_segment_mesh, (s,), SegmentMeshStruct,
            [("n_vertices", "vertex_capacity", [("vertices", np.uint32, c_uint32, 1)]),
             ("n_faces", "face_capacity", [("faces", np.uint32, c_uint32, 1),
                                           ("triangles", np.uint32, c_uint32, 3)])],
            "a segment was read")
        vertex_ids, face_ids, triangles = a["vertices"], a["faces"], a["triangles"]
        vertices = self._vertices[vertex_ids.astype(np.intp)]
        for a in (vertex_ids, face_ids, triangles, vertices):
            a.flags.writeable = False
        return SegmentMesh(segment=s, vertices=vertices, faces=triangles,
                           vertex_ids=vertex_ids, face_ids=face_ids)

    def segment_meshes(self) -> "list[Tuple[np.ndarray, np.ndarray]]":
        """Every segment of the last segmentation as ``(vertices, faces)``: ``(n, 3)`` float64
        positions and ``(m, 3)`` uint32 triangles indexing them, in segment order (see
        :meth:`segment_mesh` for the ids into this mesh)."""
        return [(m.vertices, m.faces)
                for m in (self.segment_mesh(s) for s in range(self.segment_count))]

    def boundaries(self) -> "list[Boundary]":
        """The cut curves of the last segmentation (``gcfseg_get_boundaries``): chains of mesh
        edges between faces of two labels, as open polylines (ending where three segments
        meet or at the mesh border) and closed loops. See :class:`Boundary`; one segment
        gives ``[]``."""
        p, a = self._read_sized(
            lib.gcfseg_get_boundaries, (), BoundariesStruct,
            [("n_curves", "curve_capacity", [("labels", np.uint32, c_uint32, 2),
                                             ("closed", np.uint32, c_uint32, 1),
                                             ("point_counts", np.uintp, c_size_t, 1)]),
             ("n_points", "point_capacity", [("points", np.uint32, c_uint32, 1)])],
            "its boundaries were read")
        nc = int(p.n_curves)
        labels, closed, counts, points = a["labels"], a["closed"], a["point_counts"], a["points"]
        out = []
        start = 0
        for i in range(nc):
            ids = points[start:start + int(counts[i])].copy()
            start += int(counts[i])
            xyz = self._vertices[ids.astype(np.intp)]
            ids.flags.writeable = False
            xyz.flags.writeable = False
            out.append(Boundary(labels=(int(labels[i, 0]), int(labels[i, 1])),
                                closed=bool(closed[i]), vertex_ids=ids, points=xyz))
        return out

    def fiedler_peaks(self, component: int = 0) -> FiedlerPeaks:
        """The counts and ranked candidate cuts of one component of the last Fiedler
        segmentation (see :class:`FiedlerPeaks`), whatever k that segmentation was given.
        Raises :class:`NotReadyError` before a segmentation."""
        c = _as_uint(component, "component", 2**63 - 1)
        p, a = self._read_sized(
            lib.gcfseg_get_fiedler_peaks, (c,), FiedlerPeaksStruct,
            [("n_peaks", "capacity", [("positions", np.uint32, c_uint32, 1),
                                      ("prominences", np.float64, c_double, 1)])],
            "its peaks were read")
        positions, prominences = a["positions"], a["prominences"]
        positions.flags.writeable = False
        prominences.flags.writeable = False
        return FiedlerPeaks(component=c, positions=positions, prominences=prominences,
                            level=float(p.level), floor_ratio=float(p.floor_ratio),
                            gap_ratio=float(p.gap_ratio),
                            automatic_k=int(p.automatic_k),
                            peak_rule_k=int(p.peak_rule_k))

    @property
    def gcf_component_count(self) -> int:
        """Connected components of the last GCF segmentation: the valid ``component``
        arguments of :meth:`gcf_spectrum` are ``range(this)``. Raises :class:`NotReadyError`
        unless the last segmentation is a :meth:`gcf_segment`."""
        out = c_size_t()
        self._call(lib.gcfseg_gcf_component_count, byref(out))
        return int(out.value)

    def gcf_spectrum(self, component: int = 0) -> GcfSpectrum:
        """The eigenvalues, gaps and counts of one component of the last GCF segmentation (see
        :class:`GcfSpectrum`), whatever k that segmentation was given. Raises :class:`NotReadyError` unless the last segmentation is
        a :meth:`gcf_segment` (a Fiedler segmentation or a refinement replaces it),
        :class:`InvalidArgumentError` for a component that does not exist."""
        c = _as_uint(component, "component", 2**63 - 1)
        p, a = self._read_sized(
            lib.gcfseg_get_gcf_spectrum, (c,), GcfSpectrumStruct,
            [("n_eigenvalues", "capacity", [("eigenvalues", np.float64, c_double, 1),
                                            ("gaps", np.float64, c_double, 1)])],
            "its spectrum was read")
        eigenvalues, gaps = a["eigenvalues"], a["gaps"]
        eigenvalues.flags.writeable = False
        gaps.flags.writeable = False
        return GcfSpectrum(component=c, n_vertices=int(p.n_vertices), eigenvalues=eigenvalues,
                           gaps=gaps, automatic_k=int(p.automatic_k), k=int(p.k),
                           max_k=int(p.max_k), epsilon=float(p.epsilon),
                           eigengap_k=int(p.eigengap_k))

    def compare(self, labels_a: Any, labels_b: Any) -> Quality:
        """The Princeton benchmark's measures between two per-face labelings of this mesh
        (``gcfseg_compare_segmentations``): ``labels_a`` under test, ``labels_b`` the
        reference, each ``(n_faces,)`` of non-negative integers (only equality matters).
        Needs no segmentation. Raises ``ValueError`` for a wrong shape or a value outside
        uint32."""
        arrays = []
        for name, labels in (("labels_a", labels_a), ("labels_b", labels_b)):
            a = np.asarray(labels)
            if a.shape != (self.n_faces,):
                raise ValueError(f"{name} has shape {a.shape}: give one label per face "
                                 f"({self.n_faces},)")
            if a.size and not np.issubdtype(a.dtype, np.integer):
                raise ValueError(f"{name} must hold integers, not {a.dtype}")
            if a.size and (a.min() < 0 or a.max() > 2**32 - 1):
                raise ValueError(f"{name} holds values outside uint32")
            arrays.append(np.ascontiguousarray(a, dtype=np.uint32))
        q = QualityStruct()
        q.struct_size = ctypes.sizeof(QualityStruct)
        self._call(lib.gcfseg_compare_segmentations, _ptr(arrays[0], c_uint32),
                   _ptr(arrays[1], c_uint32), self.n_faces, byref(q))
        return Quality(**{f.name: getattr(q, f.name) for f in fields(Quality)})

    # -- the GCF method ---------------------------------------------------------------------
    def compute_gcf_metric(
        self,
        *,
        initial_metric: InitialMetricName = _G["initial_metric"],
        mode: MetricModeName = _G["mode"],
        landmarks: int = _G["landmarks"],
        flow_vertices: int = _G["flow_vertices"],
        iterations: int = _G["iterations"],
        time_step: float = _G["time_step"],
        tolerance: float = _G["tolerance"],
        feature_weight: float = _G["feature_weight"],
        threads: int = _G["threads"],
        progress: ProgressArg = None,
    ) -> None:
        """Computes the GCF metric R and keeps it on the mesh (``gcfseg_compute_gcf_metric``).

        For every source vertex (every vertex in exact mode, ``landmarks`` farthest-point
        samples per component in landmark mode) the initial distance is evolved by the
        geodesic curvature flow (the GCF paper's Sect. 3.2). The metric stays in the C handle
        (there is no getter): :meth:`gcf_segment` with the same metric arguments reuses it, and
        ``fiedler_segment(weights="gcf")`` needs it. On failure the earlier metric is kept.
        This is the long computation: progress, cancel and Ctrl-C as in
        :meth:`fiedler_segment`; the GIL is released.

        Args:
            initial_metric: the distance the flow starts from: ``"heat"`` (the heat method,
                default), ``"dijkstra"`` (along edges), ``"euclidean"``, ``"gps"``.
            mode: ``"auto"`` (exact up to 1500 vertices per component, landmarks above),
                ``"exact"`` (8 n^2 bytes per component; :class:`TooLargeError` over the
                memory limit) or ``"landmark"``.
            landmarks: sources per component in landmark mode (0: the library's 64).
            flow_vertices: landmark mode runs the flows of a larger component on its
                isotropic remesh with about this many vertices, and carries the rows back
                by closest point (0: the library's 4000; ``FLOW_FULL_RESOLUTION``: never;
                otherwise at least 200).
            iterations: flow steps (the paper's 100); 0 keeps the initial distance.
            time_step: time step as a fraction of the component's surface area (scale and
                resolution free; the paper's h on an n-vertex mesh is about time_step * n).
            tolerance: early stop when a step changes no value by more than tolerance * the
                range of the initial distance (0: run every step).
            feature_weight: strength of the curvature stopping weight that slows the flow at
                creases (0: off, the paper).
            threads: worker threads (0: all cores); results do not depend on it.
            progress: as in :meth:`fiedler_segment`.

        Raises:
            InvalidArgumentError: a bad name or value. TooLargeError, CancelledError,
            BusyError, NumericalFailureError: see their docs.
        """
        params = _gcf_params(initial_metric=initial_metric, mode=mode, landmarks=landmarks,
                             flow_vertices=flow_vertices, iterations=iterations,
                             time_step=time_step, tolerance=tolerance,
                             feature_weight=feature_weight, threads=threads)
        self._long_call(lib.gcfseg_compute_gcf_metric, (byref(params),), progress,
                        "gcf_metric")

    #: Another name of :meth:`compute_gcf_metric`, kept for callers that use it.
    gcf_metric = compute_gcf_metric

    def gcf_segment(
        self,
        k: int = _G["k"],
        *,
        initial_metric: InitialMetricName = _G["initial_metric"],
        mode: MetricModeName = _G["mode"],
        landmarks: int = _G["landmarks"],
        flow_vertices: int = _G["flow_vertices"],
        iterations: int = _G["iterations"],
        time_step: float = _G["time_step"],
        tolerance: float = _G["tolerance"],
        feature_weight: float = _G["feature_weight"],
        sigma: float = _G["sigma"],
        dims: int = _G["dims"],
        restarts: int = _G["restarts"],
        seed: int = _G["seed"],
        split_connected: bool = _G["split_connected"],
        threads: int = _G["threads"],
        progress: ProgressArg = None,
    ) -> np.ndarray:
        """Segments the mesh with the GCF metric (``gcfseg_gcf_segment``).

        Computes the metric first unless the mesh holds one with the same metric arguments
        (``initial_metric`` to ``feature_weight``: see :meth:`compute_gcf_metric`), then the
        spectral embedding of the Gaussian affinity (eq. 3.12) and k-means into ``k``
        segments per connected component. The result replaces that of any earlier call and
        is kept on the mesh (:meth:`labels`, :attr:`segment_count`; :meth:`refine` cuts a
        segment again; the Fiedler getters raise :class:`NotReadyError`). Defaults are the C
        defaults (:data:`GCF_DEFAULTS`).

        Args:
            k: segments per connected component; 0 (the default) chooses it per component: k-means into
                15, then merged across boundaries that are not concave creases (the evidence:
                :meth:`gcf_spectrum`).
            sigma: sigma of the Gaussian affinity in the mesh's length unit (0: per component,
                half the median of the metric over pairs of vertices); landmark mode's uncut
                kernel uses the width that gives its landmarks exact mode's spectrum
                (0.8-0.95 sigma).
            dims: dimension of the spectral embedding (0: k).
            restarts: k-means runs, the best kept (0: the library's 50).
            seed: seed of the k-means seeding (same seed, same labels).
            split_connected: split every segment into edge-connected pieces.
            others: as in :meth:`compute_gcf_metric`.

        Returns:
            The per-face labels, uint32 array of shape ``(n_faces,)`` (as :meth:`labels`).

        Warns:
            GcfsegWarning: k above what the mesh allows (the vertex count, the distinct
                points of the embedding): segmented with the most it allows (the text is also
                in :attr:`warnings`).

        Raises:
            InvalidArgumentError: a bad name or value. TooLargeError,
            CancelledError, BusyError, NumericalFailureError: see their docs.
        """
        params = _gcf_params(k=k, initial_metric=initial_metric, mode=mode, landmarks=landmarks,
                             flow_vertices=flow_vertices, iterations=iterations,
                             time_step=time_step, tolerance=tolerance,
                             feature_weight=feature_weight, sigma=sigma, dims=dims,
                             restarts=restarts, seed=seed, split_connected=split_connected,
                             threads=threads)
        self._segmentation_call(lib.gcfseg_gcf_segment, (byref(params),), progress,
                                "gcf_segment")
        return self.labels("face")

    def gcf_distance(
        self,
        source: int,
        *,
        initial_metric: InitialMetricName = _G["initial_metric"],
        iterations: int = _G["iterations"],
        time_step: float = _G["time_step"],
        tolerance: float = _G["tolerance"],
        feature_weight: float = _G["feature_weight"],
        progress: ProgressArg = None,
    ) -> np.ndarray:
        """One evolved distance field r(source, .) (``gcfseg_gcf_distance``; the paper's Fig. 1).

        The raw field, not relative to the source, whose level sets are what the flow moves;
        ``iterations=0`` gives the initial distance (e.g. the heat-method geodesic distance).
        It does not compute or change the stored metric.

        Returns:
            float64 array of shape ``(n_vertices,)``; +inf outside the source's component and
            at unreferenced vertices.

        Raises:
            InvalidArgumentError: ``source`` out of range or referenced by no face, a bad name
            or value. CancelledError, BusyError: see their docs.
        """
        src = _as_uint(source, "source", _UINT32_MAX)
        params = _gcf_params(initial_metric=initial_metric, iterations=iterations,
                             time_step=time_step, tolerance=tolerance,
                             feature_weight=feature_weight)
        out = np.empty(self.n_vertices, dtype=np.float64)
        self._long_call(lib.gcfseg_gcf_distance,
                        (src, byref(params), _ptr(out, c_double), out.shape[0]),
                        progress, "gcf_distance")
        return out

    def __repr__(self) -> str:
        state = "closed" if self.closed else f"{self.n_vertices} vertices, {self.n_faces} faces"
        return f"<gcfseg.Mesh {state}>"



def compare(mesh: Mesh, labels_a: Any, labels_b: Any) -> Quality:
    """The Princeton benchmark's measures between two per-face labelings of ``mesh``
    (:meth:`Mesh.compare`): ``labels_a`` under test, ``labels_b`` the reference."""
    return mesh.compare(labels_a, labels_b)
