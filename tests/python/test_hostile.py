"""Hostile and odd input through the Python binding: the same catalogue as
tests/c/test_hostile.c, for what a numpy caller can pass. The error paths of the binding are in
test_errors.py; here: odd-but-accepted meshes give their documented result, and extreme values
get their own status and message (never a crash)."""

from __future__ import annotations

import numpy as np
import pytest

import gcfseg


def capsule(rings=10, segs=12, rz=4.0, ox=0.0):
    """A closed UV ellipsoid, as make_capsule in tests/c/test_hostile.c (122 vertices)."""
    v = [[ox, 0.0, -rz]]
    for r in range(rings):
        phi = np.pi * (r + 1) / (rings + 1)
        for s in range(segs):
            th = 2 * np.pi * s / segs
            v.append([ox + np.sin(phi) * np.cos(th), np.sin(phi) * np.sin(th), -rz * np.cos(phi)])
    v.append([ox, 0.0, rz])
    top = len(v) - 1

    def ring(r, s):
        return 1 + r * segs + s % segs

    f = []
    for s in range(segs):
        f.append([0, ring(0, s + 1), ring(0, s)])
        f.append([top, ring(rings - 1, s), ring(rings - 1, s + 1)])
    for r in range(rings - 1):
        for s in range(segs):
            f.append([ring(r, s), ring(r, s + 1), ring(r + 1, s + 1)])
            f.append([ring(r, s), ring(r + 1, s + 1), ring(r + 1, s)])
    return np.array(v), np.array(f, dtype=np.uint32)


def check_result(m: gcfseg.Mesh, faces: np.ndarray, count: int):
    """The documented result of every successful segmentation."""
    assert m.segment_count == count
    fl, vl, fv = m.labels("face"), m.labels("vertex"), m.fiedler_vector()
    assert fl.max() < count
    referenced = np.zeros(len(vl), bool)
    referenced[faces.ravel()] = True
    assert np.all(vl[referenced] < count) and np.all(vl[~referenced] == gcfseg.NO_LABEL)
    assert np.all(np.isfinite(fv[referenced])) and np.all(np.isnan(fv[~referenced]))


def test_huge_coordinates():
    v, f = capsule()
    ref = gcfseg.Mesh(v, f).fiedler_segment(k=3, weights="unit")
    m = gcfseg.Mesh(v * 1e300, f)
    assert np.array_equal(m.fiedler_segment(k=3, weights="unit"), ref)
    check_result(m, f, 3)
    info = m.info()
    assert np.isinf(info.surface_area) and np.isfinite(info.bbox_diagonal)
    with pytest.raises(gcfseg.NumericalFailureError) as e:
        m.fiedler_segment(k=3, weights="cotangent")
    assert "cotangent weights overflowed" in e.value.message
    check_result(m, f, 3)  # the failed call kept the earlier result


def test_denormal_and_coincident_coordinates():
    v, f = capsule()
    # Degeneracy is judged on each face's own scale (gcfseg_mesh_stats): the subnormal capsule
    # has the unit capsule's none, the coincident one has every face degenerate.
    for scaled, degenerate in ((v * 1e-310, 0), (np.ones_like(v), len(f))):
        m = gcfseg.Mesh(scaled, f)
        m.fiedler_segment(k=3, weights="unit")
        check_result(m, f, 3)
        m.fiedler_segment(k=3, weights="cotangent")
        check_result(m, f, m.segment_count)
        assert m.info().n_degenerate_faces == degenerate


def test_float32_extremes():
    v, f = capsule()
    m = gcfseg.Mesh((v / 4 * np.finfo(np.float32).max).astype(np.float32), f)
    m.fiedler_segment(k=3, weights="unit")
    check_result(m, f, 3)


def test_duplicate_faces_repeated_indices_fins_unreferenced():
    v, f = capsule()
    extra_v = np.vstack([v, [[3, 3, 3], [4, 3, 3], [9, 9, 9]]])  # two fin tips, one unused
    n = len(v)
    f2 = np.vstack([f, f[0], f[1][::-1], [[5, 5, 6], [7, 7, 7]],
                    [[f[0][0], f[0][1], n], [f[0][0], f[0][1], n + 1]]]).astype(np.uint32)
    m = gcfseg.Mesh(extra_v, f2)
    info = m.info()
    assert info.n_duplicate_faces == 2 and info.n_degenerate_faces >= 2
    assert info.n_nonmanifold_edges >= 1 and info.n_unreferenced_vertices == 1
    labels = m.fiedler_segment(k=3)
    check_result(m, f2, 3)
    assert labels[len(f)] == labels[0] and labels[len(f) + 1] == labels[1]


def test_bow_tie_is_cut_at_the_shared_vertex():
    a, fa = capsule()
    b, fb = capsule(ox=2.0)
    v = np.vstack([a, b])
    fb = fb + len(a)
    fb[fb == len(a)] = len(a) - 1  # the second's south pole glued onto the first's north pole
    f = np.vstack([fa, fb])
    m = gcfseg.Mesh(v, f)
    assert m.info().n_nonmanifold_vertices == 1 and m.info().n_components == 1
    labels = m.fiedler_segment(k=2, weights="unit")
    check_result(m, f, 2)
    assert len(set(labels[: len(fa)])) == 1 and len(set(labels[len(fa):])) == 1
    assert labels[0] != labels[-1]


def test_many_components_and_k_per_component():
    tets = []
    for c in range(500):
        o = len(tets) * 4
        tets.append(([[3 * c, 0, 0], [3 * c + 1, 0, 0], [3 * c, 1, 0], [3 * c, 0, 1]],
                     [[o, o + 2, o + 1], [o, o + 1, o + 3], [o, o + 3, o + 2], [o + 1, o + 2, o + 3]]))
    tv = np.array([p for t in tets for p in t[0]], float)
    tf = np.array([q for t in tets for q in t[1]], np.uint32)
    m = gcfseg.Mesh(tv, tf)
    assert m.info().n_components == 500
    m.fiedler_segment(k=2)  # more than any component allows: best effort
    check_result(m, tf, 500)
    m.fiedler_segment(k=1)
    check_result(m, tf, 500)
    cv, cf = capsule()
    v = np.vstack([cv, tv + [10, 0, 0]])
    f = np.vstack([cf, tf + len(cv)]).astype(np.uint32)
    m = gcfseg.Mesh(v, f)
    labels = m.fiedler_segment(k=3)
    check_result(m, f, 503)
    assert set(labels[: len(cf)]) == {0, 1, 2}
    assert np.array_equal(labels[len(cf):], 3 + np.arange(len(tf)) // 4)


def test_single_triangle():
    m = gcfseg.Mesh(np.eye(3), [[0, 1, 2]])
    assert list(m.fiedler_segment(k=1)) == [0]
    # More than the mesh allows: best effort, one segment.
    assert list(m.fiedler_segment(k=2)) == [0]
    assert list(m.fiedler_segment(k=4)) == [0]


@pytest.mark.parametrize("kwargs, needle", [
    (dict(window=1e-300), None),
    (dict(window=0.999), "best effort"),
    (dict(window=float("inf")), "window"),
    (dict(window=-0.5), "window"),
    (dict(thresholds=[1e6]), "leaves a band empty"),
    (dict(thresholds=[0.0, 0.0]), "strictly increasing"),
    (dict(thresholds=[-np.inf]), "not finite"),
    (dict(thresholds=np.zeros(122)), "params.n_thresholds = 122"),
    (dict(k=122), "best effort"),
])
def test_parameters_at_the_edges(kwargs, needle):
    v, f = capsule()
    m = gcfseg.Mesh(v, f)
    if needle is None:
        m.fiedler_segment(k=3, **kwargs)
        check_result(m, f, 3)
        return
    if needle == "best effort":  # more than the mesh allows: the most it allows
        m.fiedler_segment(k=kwargs.pop("k", 2), **kwargs)
        check_result(m, f, m.segment_count)
        return
    with pytest.raises(gcfseg.InvalidArgumentError) as e:
        m.fiedler_segment(k=kwargs.pop("k", 2), **kwargs)
    assert needle in e.value.message
    with pytest.raises(gcfseg.NotReadyError):
        m.labels()


def test_memory_limit_names_the_bytes_and_that_many_suffice():
    v, f = capsule()
    m = gcfseg.Mesh(v, f)
    m.set_memory_limit(1)
    with pytest.raises(gcfseg.TooLargeError) as e:
        m.fiedler_segment(k=3)
    assert "needs 357216 bytes, over the memory limit of 1 bytes" in e.value.message
    m.set_memory_limit(357216)
    m.fiedler_segment(k=3)
    check_result(m, f, 3)
