"""gcfseg: spectral segmentation of triangle meshes, from Python.

A thin ctypes binding of the ``libgcfseg`` C API (bundled in this package): numpy arrays in,
numpy arrays out, no algorithm in Python. ::

    import gcfseg
    mesh = gcfseg.Mesh(vertices, faces)          # (n, 3) and (m, 3) arrays, any int/float dtype
    labels = mesh.fiedler_segment(k=4)           # per-face labels; defaults are the C defaults
    vertex_labels = mesh.labels(per="vertex")
    profile = mesh.fiedler_profile()             # the paper's Fig. 8 data
    gcfseg.plot.plot_fiedler_profile(profile)    # needs matplotlib
    labels = mesh.gcf_segment(k=4, mode="landmark")   # the GCF method (paper 1)
    field = mesh.gcf_distance(0, iterations=0)   # heat-method geodesic distance from vertex 0
    q = gcfseg.compare(mesh, labels, truth)      # Princeton benchmark measures vs ground truth

Errors are :class:`GcfsegError` subclasses, one per C status. A segmentation asked for more
than the mesh allows (a k too large) does the most it can and issues a :class:`GcfsegWarning`
(also kept in ``mesh.warnings``).
"""

from __future__ import annotations

from ._library import LIBRARY_FILENAME, LibraryNotFoundError, lib as _lib, library_path
from .errors import (
    ERRORS_BY_STATUS,
    BufferTooSmallError,
    BusyError,
    CancelledError,
    GcfsegError,
    GcfsegWarning,
    InternalError,
    InvalidArgumentError,
    InvalidMeshError,
    NotReadyError,
    NullPointerError,
    NumericalFailureError,
    TooLargeError,
    error_for_status,
    status_name,
)
from .mesh import (
    FIEDLER_DEFAULTS,
    FILTERS,
    FLOW_FULL_RESOLUTION,
    GCF_DEFAULTS,
    INITIAL_METRICS,
    METRIC_MODES,
    NO_LABEL,
    WEIGHTS,
    Boundary,
    FiedlerPeaks,
    FiedlerProfile,
    GcfSpectrum,
    Mesh,
    MeshInfo,
    Quality,
    compare,
    SegmentMesh,
)
from .adapters import (
    from_openmesh,
    from_pymeshlab,
    from_trimesh,
    to_openmesh,
    to_pymeshlab,
    to_trimesh,
)
from . import plot
from .io import load, read_mesh

try:
    from importlib.metadata import PackageNotFoundError, version as _dist_version

    try:
        __version__ = _dist_version("gcfseg")
    except PackageNotFoundError:  # used from the source tree
        __version__ = _lib.gcfseg_version().decode()
except ImportError:  # pragma: no cover
    __version__ = _lib.gcfseg_version().decode()


def library_version() -> str:
    """The loaded library's version, ``"MAJOR.MINOR.PATCH"`` (``gcfseg_version``)."""
    return _lib.gcfseg_version().decode()


def abi_version() -> int:
    """The loaded library's ABI version (``gcfseg_abi_version``)."""
    return int(_lib.gcfseg_abi_version())


__all__ = [
    "Mesh",
    "MeshInfo",
    "FiedlerPeaks",
    "GcfSpectrum",
    "Quality",
    "compare",
    "FiedlerProfile",
    "SegmentMesh",
    "Boundary",
    "FIEDLER_DEFAULTS",
    "FLOW_FULL_RESOLUTION",
    "GCF_DEFAULTS",
    "INITIAL_METRICS",
    "METRIC_MODES",
    "WEIGHTS",
    "FILTERS",
    "NO_LABEL",
    "GcfsegError",
    "GcfsegWarning",
    "NullPointerError",
    "InvalidMeshError",
    "InvalidArgumentError",
    "NotReadyError",
    "BufferTooSmallError",
    "TooLargeError",
    "NumericalFailureError",
    "CancelledError",
    "BusyError",
    "InternalError",
    "ERRORS_BY_STATUS",
    "LibraryNotFoundError",
    "error_for_status",
    "status_name",
    "from_pymeshlab",
    "to_pymeshlab",
    "from_trimesh",
    "to_trimesh",
    "from_openmesh",
    "to_openmesh",
    "plot",
    "library_path",
    "library_version",
    "abi_version",
    "LIBRARY_FILENAME",
    "__version__",
]
__all__ += ["load", "read_mesh"]
