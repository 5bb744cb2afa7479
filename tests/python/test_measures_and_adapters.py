"""Mesh measures against pymeshlab's own filters (and trimesh's), and the adapters."""

from __future__ import annotations

import importlib.util
import numpy as np
import pytest

import gcfseg

from conftest import box_mesh, data_meshes, load_arrays, mesh_id, sample_meshes, shared_meshes

pymeshlab = pytest.importorskip("pymeshlab")

ALL = data_meshes() + shared_meshes() + sample_meshes()


@pytest.mark.parametrize("path", ALL, ids=[mesh_id(p) for p in ALL])
def test_info_against_pymeshlab_measures(path):
    """gcfseg's counts against MeshLab's get_topological_measures / get_geometric_measures,
    on the same arrays.

    Compared where the two define the same thing: vertices, faces, edges, boundary edges,
    unreferenced vertices, surface area and bounding-box diagonal always; connected
    components only without non-manifold vertices (gcfseg joins components through a shared
    vertex, MeshLab only through edges: the hourglass); non-manifold edges as zero / non-zero
    (MeshLab's count on a non-manifold edge varies between loads of the same file: 1 or 3 on
    fan3.obj), non-manifold vertices only on edge-manifold meshes (MeshLab does not count them
    otherwise)."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    pm = ms.current_mesh()
    info = gcfseg.from_pymeshlab(ms).info()
    topo = ms.get_topological_measures()
    geo = ms.get_geometric_measures()
    assert info.n_vertices == topo["vertices_number"] == pm.vertex_number()
    assert info.n_faces == topo["faces_number"] == pm.face_number()
    assert info.n_edges == topo["edges_number"]
    assert info.n_boundary_edges == topo["boundary_edges"]
    assert info.n_unreferenced_vertices == topo["unreferenced_vertices"]
    assert info.surface_area == pytest.approx(geo["surface_area"], rel=1e-6)
    assert info.bbox_diagonal == pytest.approx(pm.bounding_box().diagonal(), rel=1e-6)
    if info.n_nonmanifold_vertices == 0:
        assert info.n_components == topo["connected_components_number"]
    assert (info.n_nonmanifold_edges == 0) == (topo["non_two_manifold_edges"] == 0)
    if info.n_nonmanifold_edges == 0:
        assert info.n_nonmanifold_vertices == topo["non_two_manifold_vertices"]
        assert topo["is_mesh_two_manifold"] == (info.n_nonmanifold_vertices == 0)


@pytest.mark.parametrize("path", data_meshes()[:3], ids=[mesh_id(p) for p in data_meshes()[:3]])
def test_info_against_trimesh(path):
    trimesh = pytest.importorskip("trimesh")
    v, f = load_arrays(path)
    tm = trimesh.Trimesh(v, f, process=False)
    info = gcfseg.from_trimesh(tm).info()
    assert info.surface_area == pytest.approx(tm.area, rel=1e-12)
    assert info.n_edges == len(tm.edges_unique)
    assert info.n_components == len(trimesh.graph.connected_components(tm.edges))
    assert info.bbox_diagonal == pytest.approx(np.linalg.norm(tm.extents), rel=1e-12)


# -- pymeshlab adapter ------------------------------------------------------------------------

def test_from_pymeshlab_mesh_and_meshset():
    path = data_meshes()[0]
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    a, b = gcfseg.from_pymeshlab(ms), gcfseg.from_pymeshlab(ms.current_mesh())
    v, f = load_arrays(path)
    for m in (a, b):
        np.testing.assert_array_equal(m.vertices, v)
        np.testing.assert_array_equal(m.faces, f)


def test_to_pymeshlab_writes_quality_colour_and_attribute():
    v, f = load_arrays(data_meshes()[0])
    mesh = gcfseg.Mesh(v, f)
    plain = gcfseg.to_pymeshlab(mesh)  # before a segmentation: geometry only
    assert plain.vertex_number() == len(v) and not plain.has_face_scalar()
    labels = mesh.fiedler_segment(k=4)
    vlabels = mesh.labels("vertex")
    pm = gcfseg.to_pymeshlab(mesh)
    np.testing.assert_array_equal(pm.vertex_matrix(), v)
    np.testing.assert_array_equal(pm.face_matrix(), f)
    np.testing.assert_array_equal(pm.face_scalar_array(), labels)
    np.testing.assert_array_equal(pm.vertex_scalar_array(), vlabels)
    np.testing.assert_array_equal(pm.face_custom_scalar_attribute_array("gcfseg_label"), labels)
    np.testing.assert_array_equal(pm.vertex_custom_scalar_attribute_array("gcfseg_label"), vlabels)
    colors = pm.face_color_matrix()
    for s in range(4):  # one colour per segment, four different colours
        assert len(np.unique(np.round(colors[labels == s], 3), axis=0)) == 1
    assert len(np.unique(np.round(colors, 3), axis=0)) == 4
    # MeshLab sees the quality: select segment 2 by a condition on face quality.
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pm, "segmented")
    ms.compute_selection_by_condition_per_face(condselect="fq == 2")
    assert ms.current_mesh().selected_face_number() == int(np.sum(labels == 2))
    # Explicit labels, and a wrong shape.
    pm2 = gcfseg.to_pymeshlab(mesh, face_labels=np.zeros(len(f), int))
    assert np.all(pm2.face_scalar_array() == 0)
    with pytest.raises(ValueError, match="face_labels must have shape"):
        gcfseg.to_pymeshlab(mesh, face_labels=np.zeros(3))


def test_unreferenced_vertices_get_quality_minus_one():
    v, f = box_mesh()
    v = np.vstack([v, [[5.0, 5.0, 5.0]]])  # vertex 12: in no face
    mesh = gcfseg.Mesh(v, f)
    mesh.fiedler_segment(k=2)
    assert mesh.labels("vertex")[12] == gcfseg.NO_LABEL
    assert np.isnan(mesh.fiedler_vector()[12])
    pm = gcfseg.to_pymeshlab(mesh)
    assert pm.vertex_scalar_array()[12] == -1.0
    np.testing.assert_allclose(pm.vertex_color_matrix()[12, :3], gcfseg.colors.NO_LABEL_COLOR)


# -- trimesh and OpenMesh adapters ---------------------------------------------------------------

def test_trimesh_round_trip():
    trimesh = pytest.importorskip("trimesh")
    v, f = load_arrays(data_meshes()[0])
    mesh = gcfseg.from_trimesh(trimesh.Trimesh(v, f, process=False))
    labels = mesh.fiedler_segment(k=3)
    tm = gcfseg.to_trimesh(mesh)
    np.testing.assert_array_equal(tm.faces, f)
    np.testing.assert_array_equal(tm.face_attributes["gcfseg_label"], labels)
    np.testing.assert_array_equal(tm.vertex_attributes["gcfseg_label"], mesh.labels("vertex"))
    fc = tm.visual.face_colors
    assert fc.shape == (len(f), 4) and len(np.unique(fc, axis=0)) == 3
    again = gcfseg.from_trimesh(tm)
    np.testing.assert_array_equal(again.fiedler_segment(k=3), labels)


def test_openmesh_adapter_if_installed():
    om = pytest.importorskip("openmesh", reason="OpenMesh's Python module is not installed")
    v, f = load_arrays(data_meshes()[0])
    mesh = gcfseg.from_openmesh(om.TriMesh(v, f))
    labels = mesh.fiedler_segment()
    out = gcfseg.to_openmesh(mesh)
    np.testing.assert_array_equal(out.face_property_array("gcfseg_label"), labels)


def test_openmesh_missing_gives_a_clear_import_error():
    if importlib.util.find_spec("openmesh") is not None:
        pytest.skip("openmesh is installed")
    with pytest.raises(ImportError, match="pip install openmesh"):
        gcfseg.to_openmesh(gcfseg.Mesh(*box_mesh()))
