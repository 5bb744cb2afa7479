"""Isotropic remeshing against MeshLab's "Isotropic Explicit Remeshing"
(pymeshlab's ``meshing_isotropic_explicit_remeshing``) on real meshes: the same target edge
length, then edge-length statistics and the Hausdorff distance to the input, both measured by
pymeshlab; and the homogenised segmentation through the binding."""

from __future__ import annotations

import numpy as np
import pytest

import gcfseg
from conftest import DATA_DIR, load_arrays

pymeshlab = pytest.importorskip("pymeshlab")


def _edge_stats(vertices: np.ndarray, faces: np.ndarray):
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    length = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    return float(length.mean()), float(length.std() / length.mean())


def _hausdorff(ms, a: int, b: int, n: int) -> float:
    """Symmetric Hausdorff distance between meshes a and b of a MeshSet, by pymeshlab."""
    d1 = ms.get_hausdorff_distance(sampledmesh=a, targetmesh=b, samplevert=True,
                                   samplenum=n)["max"]
    d2 = ms.get_hausdorff_distance(sampledmesh=b, targetmesh=a, samplevert=True,
                                   samplenum=n)["max"]
    return max(d1, d2)


@pytest.mark.parametrize("name", ["decimated-knight.off", "camelhead.off"])
def test_against_meshlab_isotropic_remeshing(name):
    vertices, faces = load_arrays(DATA_DIR / name)
    diag = float(np.linalg.norm(vertices.max(0) - vertices.min(0)))
    target = 0.015 * diag
    with gcfseg.Mesh(vertices, faces) as mesh:
        ours = mesh.isotropic_remesh(target, iterations=10, feature_angle_deg=30)
        ov, of = ours.vertices, ours.faces
        ours.close()
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertices, faces))                       # 0: input
    ms.add_mesh(pymeshlab.Mesh(vertices, faces))                       # 1: MeshLab's
    ms.meshing_isotropic_explicit_remeshing(iterations=10, targetlen=pymeshlab.PureValue(target),
                                            featuredeg=30)
    theirs = ms.current_mesh()
    tv, tf = theirs.vertex_matrix(), theirs.face_matrix()
    ms.add_mesh(pymeshlab.Mesh(ov, of.astype(np.int32)))               # 2: ours
    n = 20 * max(len(ov), len(tv))
    h_ours, h_theirs = _hausdorff(ms, 2, 0, n), _hausdorff(ms, 1, 0, n)
    (m_ours, cv_ours), (m_theirs, cv_theirs) = _edge_stats(ov, of), _edge_stats(tv, tf)
    _, cv_in = _edge_stats(vertices, faces)
    print(f"{name}: L = {target:.4g}; input cv {cv_in:.3f}; "
          f"gcfseg {len(ov)} v, mean {m_ours / target:.3f} L, cv {cv_ours:.3f}, "
          f"Hausdorff {h_ours / diag:.2e} diag; "
          f"MeshLab {len(tv)} v, mean {m_theirs / target:.3f} L, cv {cv_theirs:.3f}, "
          f"Hausdorff {h_theirs / diag:.2e} diag")
    assert abs(m_ours / target - 1) < 0.15
    assert abs(m_ours / m_theirs - 1) < 0.15
    assert cv_ours < max(1.5 * cv_theirs, cv_theirs + 0.05)
    assert h_ours < max(2.0 * h_theirs, 0.005 * diag)
    assert 0.7 < len(ov) / len(tv) < 1.4


def test_homogenised_segmentation_through_the_binding():
    vertices, faces = load_arrays(DATA_DIR / "decimated-knight.off")
    with gcfseg.Mesh(vertices, faces) as mesh:
        labels = mesh.fiedler_segment_homogenised(k=3, target_edge_length=0.0)
        assert labels.shape == (mesh.n_faces,)
        assert mesh.segment_count >= 3 and set(np.unique(labels)) == set(range(mesh.segment_count))
        assert np.all(np.isfinite(mesh.fiedler_vector()))
        assert mesh.fiedler_component_count == 0
        with pytest.raises(gcfseg.InvalidArgumentError, match="iterations"):
            mesh.fiedler_segment_homogenised(k=3, iterations=0)
        with pytest.raises(gcfseg.InvalidArgumentError, match="weights"):
            mesh.fiedler_segment_homogenised(k=3, weights="gcf")
        with pytest.raises(gcfseg.InvalidArgumentError, match="target_edge_length"):
            mesh.isotropic_remesh(-1.0)


# Landmarks and a short flow: these tests are about the binding, not the metric.
GCF_FAST = dict(mode="landmark", landmarks=16, iterations=10)


def test_gcf_homogenised_segmentation_through_the_binding():
    vertices, faces = load_arrays(DATA_DIR / "decimated-knight.off")
    with gcfseg.Mesh(vertices, faces) as mesh:
        stages = []
        labels = mesh.gcf_segment_homogenised(k=3, **GCF_FAST, remesh_iterations=5,
                                              progress=lambda x, s: stages.append(s))
        assert labels.shape == (mesh.n_faces,)
        assert mesh.segment_count >= 2
        assert set(np.unique(labels)) == set(range(mesh.segment_count))
        vl = mesh.labels("vertex")
        assert np.all(vl < mesh.segment_count)
        # The remesher's stages, the metric's, then the transfer.
        for stage in ("remesh", "remesh-split", "remesh-project", "gcf-flow", "transfer labels"):
            assert stage in stages, stage
        # A GCF result: no Fiedler vector; and no metric kept for GCF weights.
        with pytest.raises(gcfseg.NotReadyError):
            mesh.fiedler_vector()
        with pytest.raises(gcfseg.NotReadyError, match="gcfseg_compute_gcf_metric"):
            mesh.fiedler_segment(k=2, weights="gcf")
        # Export works on the labels of this mesh.
        parts = mesh.segment_meshes()
        assert sum(len(f) for _, f in parts) == mesh.n_faces
        auto = mesh.gcf_segment_homogenised(k=0, **GCF_FAST)  # the remeshed mesh's parts
        assert 2 <= mesh.segment_count <= 15 and auto.max() + 1 == mesh.segment_count
        labels = mesh.gcf_segment_homogenised(k=3, **GCF_FAST)
        with pytest.raises(gcfseg.InvalidArgumentError, match="iterations"):
            mesh.gcf_segment_homogenised(k=3, **GCF_FAST, remesh_iterations=0)
        with pytest.raises(gcfseg.InvalidArgumentError, match="time_step"):
            mesh.gcf_segment_homogenised(k=3, **dict(GCF_FAST, time_step=-1.0))
        with pytest.raises(gcfseg.InvalidArgumentError, match="flow_vertices is 100"):
            mesh.gcf_segment_homogenised(k=3, **GCF_FAST, flow_vertices=100)
        assert np.array_equal(mesh.labels("face"), labels)  # failures keep the result


@pytest.mark.parametrize("call", ["isotropic_remesh", "fiedler_segment_homogenised",
                                  "gcf_segment_homogenised"])
def test_a_callback_that_cancels_at_the_first_report(call):
    vertices, faces = load_arrays(DATA_DIR / "decimated-knight.off")
    with gcfseg.Mesh(vertices, faces) as mesh:
        before = mesh.fiedler_segment(k=2)
        reports = []

        def cancel(fraction, stage):
            reports.append((fraction, stage))
            return False

        kwargs = dict(GCF_FAST) if call == "gcf_segment_homogenised" else {}
        with pytest.raises(gcfseg.CancelledError, match="during 'remesh'"):
            getattr(mesh, call)(progress=cancel, **kwargs)
        assert reports == [(0.0, "remesh")]
        # The earlier result is kept and the mesh stays usable.
        assert np.array_equal(mesh.labels("face"), before)
        assert mesh.isotropic_remesh(progress=lambda x, s: True).n_faces > 0


def test_remesh_progress_within_rounds_and_a_cancel_there():
    vertices, faces = load_arrays(DATA_DIR / "decimated-knight.off")
    with gcfseg.Mesh(vertices, faces) as mesh:
        reports = []
        out = mesh.isotropic_remesh(iterations=3, progress=lambda x, s: reports.append((x, s)))
        fractions = [x for x, _ in reports]
        assert fractions == sorted(fractions) and fractions[0] == 0.0 and fractions[-1] == 1.0
        steps = ["remesh-split", "remesh-collapse", "remesh-flip", "remesh-relax",
                 "remesh-project"]
        # Each step once per round, in order (a step of many edges reports within itself too).
        changes = [s for i, (_, s) in enumerate(reports) if i == 0 or s != reports[i - 1][1]]
        assert changes == ["remesh"] + steps * 3 + ["remesh"]
        quiet = mesh.isotropic_remesh(iterations=3)
        assert np.array_equal(out.vertices, quiet.vertices)  # reporting changes nothing
        # Cancelled in the second round's relaxation.
        calls = []

        def stop_in_round_two(fraction, stage):
            calls.append(stage)
            return not (stage == "remesh-relax" and fraction > 1 / 3)

        with pytest.raises(gcfseg.CancelledError, match="during 'remesh-relax'"):
            mesh.isotropic_remesh(iterations=3, progress=stop_in_round_two)
        assert calls.count("remesh-relax") == 2
