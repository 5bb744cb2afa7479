"""Segment export through the binding: per-segment meshes that reassemble the input exactly,
and the cut curves, on the README's box and a real mesh read by pymeshlab."""

from __future__ import annotations

import numpy as np
import pytest

import gcfseg
from conftest import box_mesh, load_arrays, DATA_DIR


def _check_parts(mesh: gcfseg.Mesh, face_labels: np.ndarray) -> None:
    seen = np.zeros(mesh.n_faces, dtype=int)
    parts = mesh.segment_meshes()
    assert len(parts) == mesh.segment_count
    for s, (verts, faces) in enumerate(parts):
        part = mesh.segment_mesh(s)
        assert np.array_equal(part.vertices, verts) and np.array_equal(part.faces, faces)
        assert verts.dtype == np.float64 and faces.dtype == np.uint32
        assert np.all(face_labels[part.face_ids] == s)
        # Re-indexed triangles are the original ones, corner for corner.
        assert np.array_equal(part.vertex_ids[faces], mesh.faces[part.face_ids])
        assert np.array_equal(verts, mesh.vertices[part.vertex_ids])
        assert np.array_equal(np.unique(faces), np.arange(len(verts)))
        seen[part.face_ids] += 1
    assert np.all(seen == 1)


def test_box_in_two_reassembles_and_has_one_loop():
    vertices, faces = box_mesh()
    with gcfseg.Mesh(vertices, faces) as mesh:
        labels = mesh.fiedler_segment(k=2)
        _check_parts(mesh, labels)
        curves = mesh.boundaries()
        assert len(curves) == 1
        (c,) = curves
        assert c.labels == (0, 1) and c.closed
        assert c.points.shape == (len(c.vertex_ids), 3)
        # Every cut edge joins two mesh vertices and separates the two labels.
        edges = {tuple(sorted(e)) for f in mesh.faces for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))}
        ring = list(c.vertex_ids) + [c.vertex_ids[0]]
        for a, b in zip(ring, ring[1:]):
            assert (min(a, b), max(a, b)) in edges


def test_real_mesh_parts_and_curves():
    vertices, faces = load_arrays(DATA_DIR / "decimated-knight.off")
    with gcfseg.Mesh(vertices, faces) as mesh:
        labels = mesh.fiedler_segment(k=4)
        _check_parts(mesh, labels)
        curves = mesh.boundaries()
        assert curves, "four segments have cuts between them"
        pairs = [c.labels for c in curves]
        assert pairs == sorted(pairs)
        for c in curves:
            assert c.labels[0] < c.labels[1] < mesh.segment_count
            assert len(c.vertex_ids) >= (3 if c.closed else 2)


def test_errors():
    vertices, faces = box_mesh()
    with gcfseg.Mesh(vertices, faces) as mesh:
        with pytest.raises(gcfseg.NotReadyError):
            mesh.segment_mesh(0)
        with pytest.raises(gcfseg.NotReadyError):
            mesh.boundaries()
        mesh.fiedler_segment(k=1)
        assert mesh.boundaries() == []
        with pytest.raises(gcfseg.InvalidArgumentError, match="segment 1 does not exist"):
            mesh.segment_mesh(1)
        with pytest.raises((ValueError, OverflowError, TypeError)):
            mesh.segment_mesh(-1)
