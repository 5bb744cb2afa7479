"""Conversions from and to other Python mesh libraries (each imported only when used).

* pymeshlab: :func:`from_pymeshlab` (a ``pymeshlab.Mesh`` or the current mesh of a
  ``MeshSet``), :func:`to_pymeshlab` (labels into face/vertex quality, colour and a custom
  scalar attribute ``gcfseg_label``);
* trimesh: :func:`from_trimesh`, :func:`to_trimesh` (labels into ``face_attributes`` /
  ``vertex_attributes`` and face colours);
* OpenMesh's Python module ``openmesh``: :func:`from_openmesh`, :func:`to_openmesh` (labels into
  the face/vertex property ``gcfseg_label`` and colours).

The labels written are those given, or by default the mesh's current ones (after
:meth:`Mesh.fiedler_segment`); unreferenced vertices (``NO_LABEL``) get quality -1 and grey.
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

from .colors import label_colors
from .errors import NotReadyError
from .mesh import NO_LABEL, Mesh

__all__ = [
    "from_pymeshlab",
    "to_pymeshlab",
    "from_trimesh",
    "to_trimesh",
    "from_openmesh",
    "to_openmesh",
]


def _labels_or_current(mesh: Mesh, face_labels, vertex_labels) -> Tuple[Optional[np.ndarray],
                                                                        Optional[np.ndarray]]:
    if face_labels is None and vertex_labels is None:
        try:
            return mesh.labels("face"), mesh.labels("vertex")
        except NotReadyError:
            return None, None
    out = []
    for labels, n, what in ((face_labels, mesh.n_faces, "face_labels"),
                            (vertex_labels, mesh.n_vertices, "vertex_labels")):
        if labels is not None:
            labels = np.asarray(labels)
            if labels.shape != (n,):
                raise ValueError(f"{what} must have shape ({n},), got {labels.shape}")
        out.append(labels)
    return out[0], out[1]


def _quality(labels: np.ndarray) -> np.ndarray:
    q = labels.astype(np.float64)
    q[labels.astype(np.int64) == NO_LABEL] = -1.0
    return q


def _import(name: str, pip_name: str):
    try:
        return __import__(name)
    except ImportError as e:
        raise ImportError(f"this adapter needs the '{name}' module: pip install {pip_name} "
                          f"({e})") from e


# -- pymeshlab ---------------------------------------------------------------------------------

def from_pymeshlab(mesh: Any) -> Mesh:
    """A :class:`Mesh` from a ``pymeshlab.Mesh``, or from the current mesh of a
    ``pymeshlab.MeshSet``."""
    if hasattr(mesh, "current_mesh"):
        mesh = mesh.current_mesh()
    return Mesh(mesh.vertex_matrix(), mesh.face_matrix())


def to_pymeshlab(mesh: Mesh, face_labels: Optional[Any] = None,
                 vertex_labels: Optional[Any] = None) -> Any:
    """A new ``pymeshlab.Mesh`` with the geometry of ``mesh`` and its labels written into
    face and vertex quality (``f_scalar_array``, ``v_scalar_array``), colour
    (``f_color_matrix``, ``v_color_matrix``: one colour per segment) and the custom scalar
    attributes ``gcfseg_label``. Labels default to the mesh's current segmentation (none
    written before one). Add it to a MeshSet with ``ms.add_mesh(m, "segmented")``."""
    pymeshlab = _import("pymeshlab", "pymeshlab")
    fl, vl = _labels_or_current(mesh, face_labels, vertex_labels)
    kwargs = {}
    if fl is not None:
        kwargs["f_scalar_array"] = _quality(fl)
        kwargs["f_color_matrix"] = label_colors(fl)
    if vl is not None:
        kwargs["v_scalar_array"] = _quality(vl)
        kwargs["v_color_matrix"] = label_colors(vl)
    out = pymeshlab.Mesh(vertex_matrix=mesh.vertices,
                         face_matrix=mesh.faces.astype(np.int32), **kwargs)
    if fl is not None:
        out.add_face_custom_scalar_attribute(_quality(fl), "gcfseg_label")
    if vl is not None:
        out.add_vertex_custom_scalar_attribute(_quality(vl), "gcfseg_label")
    return out


# -- trimesh -----------------------------------------------------------------------------------

def from_trimesh(mesh: Any) -> Mesh:
    """A :class:`Mesh` from a ``trimesh.Trimesh`` (its vertices and faces as they are)."""
    return Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))


def to_trimesh(mesh: Mesh, face_labels: Optional[Any] = None,
               vertex_labels: Optional[Any] = None) -> Any:
    """A ``trimesh.Trimesh`` (``process=False``: vertices and faces kept as they are) with the
    labels in ``face_attributes["gcfseg_label"]`` / ``vertex_attributes["gcfseg_label"]`` and
    one face colour per segment."""
    trimesh = _import("trimesh", "trimesh")
    fl, vl = _labels_or_current(mesh, face_labels, vertex_labels)
    out = trimesh.Trimesh(vertices=np.array(mesh.vertices), faces=np.array(mesh.faces, np.int64),
                          process=False)
    if fl is not None:
        out.visual.face_colors = np.round(255 * label_colors(fl)).astype(np.uint8)
        out.face_attributes["gcfseg_label"] = np.asarray(fl)
    if vl is not None:
        out.vertex_attributes["gcfseg_label"] = np.asarray(vl)
    return out


# -- OpenMesh ----------------------------------------------------------------------------------

def from_openmesh(mesh: Any) -> Mesh:
    """A :class:`Mesh` from an ``openmesh.TriMesh`` (``points()``,
    ``face_vertex_indices()``)."""
    return Mesh(np.asarray(mesh.points()), np.asarray(mesh.face_vertex_indices()))


def to_openmesh(mesh: Mesh, face_labels: Optional[Any] = None,
                vertex_labels: Optional[Any] = None) -> Any:
    """An ``openmesh.TriMesh`` with the labels in the face/vertex property ``gcfseg_label``
    and one face colour per segment. Needs OpenMesh's Python module (``pip install
    openmesh``, which builds from source)."""
    om = _import("openmesh", "openmesh")
    fl, vl = _labels_or_current(mesh, face_labels, vertex_labels)
    out = om.TriMesh(np.array(mesh.vertices), np.array(mesh.faces, dtype=np.int32))
    if fl is not None:
        out.set_face_property_array("gcfseg_label", np.asarray(fl, dtype=np.int64))
        out.request_face_colors()
        rgba = label_colors(fl)
        for fh in out.faces():
            out.set_color(fh, rgba[fh.idx()])
    if vl is not None:
        out.set_vertex_property_array("gcfseg_label", np.asarray(vl, dtype=np.int64))
    return out
