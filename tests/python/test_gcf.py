"""The GCF method through the binding: the same bits as the C API, pymeshlab's geodesic
distances as the oracle of the initial (heat-method) metric, errors, progress and Ctrl-C.

The exact GCF metric is slow (milliseconds per vertex per flow step), so these tests use the
502-vertex knight of tests/data, landmark mode and few flow steps: each call takes well under
a second.
"""

from __future__ import annotations

import ctypes
import inspect
import os
import signal
import threading
import time

import numpy as np
import pytest

import gcfseg
from gcfseg import _library as L
from gcfseg.errors import check

from conftest import DATA_DIR, box_mesh, load_arrays

KNIGHT = DATA_DIR / "decimated-knight.off"  # 502 vertices, 1000 faces, closed
BUNNY = DATA_DIR / "bunny.off"  # 3485 vertices, with holes in its base

# Small enough for a test, far enough from the defaults to check that every field arrives.
FAST = dict(mode="landmark", landmarks=24, iterations=12)


def knight():
    return load_arrays(KNIGHT)


def c_keys(**params):
    """Python keyword arguments -> c_reference's FIELD=value keys (enum names to values)."""
    keys = {}
    for name, value in params.items():
        if name == "initial_metric":
            value = gcfseg.INITIAL_METRICS[value]
        elif name == "mode":
            value = gcfseg.METRIC_MODES[value]
        elif name == "split_connected":
            value = int(value)
        keys[name] = value
    return keys


# -- declarations against the header -----------------------------------------------------------

def test_gcf_params_layout_matches_the_header(c_layout):
    cls = L.GcfParams
    name = "gcfseg_gcf_params"
    assert int(c_layout[f"sizeof.{name}"]) == ctypes.sizeof(cls)
    c_fields = [k.split(".", 1)[1] for k in c_layout if k.startswith(name + ".")]
    assert c_fields == [f for f, *_ in cls._fields_]
    for field, *_ in cls._fields_:
        offset, size = (int(x) for x in c_layout[f"{name}.{field}"].split())
        assert (getattr(cls, field).offset, getattr(cls, field).size) == (offset, size), field


def test_gcf_defaults_are_the_c_defaults(c_layout):
    d = gcfseg.GCF_DEFAULTS
    assert int(c_layout["gcf_default.struct_size"]) == ctypes.sizeof(L.GcfParams)
    for key in ("k", "landmarks", "iterations", "threads", "dims", "restarts", "seed",
                "flow_vertices"):
        assert d[key] == int(c_layout[f"gcf_default.{key}"]), key
    for key in ("time_step", "tolerance", "feature_weight", "sigma"):
        assert d[key] == float(c_layout[f"gcf_default.{key}"]), key
    assert d["split_connected"] == bool(int(c_layout["gcf_default.split_connected"]))
    assert gcfseg.INITIAL_METRICS[d["initial_metric"]] == int(c_layout["gcf_default.initial_metric"])
    assert gcfseg.METRIC_MODES[d["mode"]] == int(c_layout["gcf_default.mode"])
    for method in (gcfseg.Mesh.gcf_segment, gcfseg.Mesh.compute_gcf_metric,
                   gcfseg.Mesh.gcf_distance):
        for name, p in inspect.signature(method).parameters.items():
            if name in d:
                assert p.default == d[name], (method.__name__, name)
    assert gcfseg.Mesh.gcf_metric is gcfseg.Mesh.compute_gcf_metric


def test_gcf_constants_match_the_header(c_layout):
    assert gcfseg.INITIAL_METRICS == {
        n: int(c_layout[f"const.GCFSEG_METRIC_{n.upper()}"])
        for n in ("heat", "dijkstra", "euclidean", "gps")}
    assert gcfseg.METRIC_MODES == {
        n: int(c_layout[f"const.GCFSEG_MODE_{n.upper()}"]) for n in ("auto", "exact", "landmark")}


# -- results against the C API ----------------------------------------------------------------

GCF_CASES = {
    "landmark-heat-k4": dict(k=4, **FAST),
    "landmark-dijkstra-k3-sigma": dict(k=3, initial_metric="dijkstra", sigma=0.05, **FAST),
    "landmark-euclidean-k5-dims-split": dict(k=5, initial_metric="euclidean", dims=6,
                                             split_connected=True, restarts=3, seed=7, **FAST),
    "landmark-gps-feature-step": dict(k=4, initial_metric="gps", feature_weight=1.0,
                                      time_step=0.02, tolerance=1e-4, **FAST),
    "initial-metric-only": dict(k=4, mode="landmark", landmarks=16, iterations=0),
    "exact-3-steps": dict(k=4, mode="exact", iterations=3),
    "landmark-on-a-proxy": dict(k=4, flow_vertices=250, **FAST),
    "flow-vertices-error": dict(k=4, flow_vertices=100, **FAST),
    "automatic-k": dict(k=0, **FAST),
    "bad-time-step-error": dict(time_step=-1.0, **FAST),
}


@pytest.mark.parametrize("params", list(GCF_CASES.values()), ids=list(GCF_CASES))
def test_gcf_segment_equals_the_c_api(run_c_gcf, params):
    v, f = knight()
    c = run_c_gcf(v, f, **c_keys(**params))
    mesh = gcfseg.Mesh(v, f)
    try:
        labels = mesh.gcf_segment(**params)
    except gcfseg.GcfsegError as e:
        assert (e.status, e.message) == (c.status, c.message)
        assert e.status == gcfseg.InvalidArgumentError.STATUS
        return
    assert c.status == 0, c.message
    assert mesh.segment_count == c.count
    np.testing.assert_array_equal(labels, c.face_labels)
    np.testing.assert_array_equal(mesh.labels("vertex"), c.vertex_labels)
    if not params.get("split_connected") and params["k"] > 0:
        assert c.count == params["k"]


def test_gcf_segment_then_refine_equals_the_c_api(run_c_gcf):
    v, f = knight()
    c = run_c_gcf(v, f, refine=1, refine_k=2, **c_keys(k=3, **FAST))
    mesh = gcfseg.Mesh(v, f)
    mesh.gcf_segment(k=3, **FAST)
    with pytest.raises(gcfseg.NotReadyError):  # the Fiedler getters: not after GCF
        mesh.fiedler_vector()
    with pytest.raises(gcfseg.NotReadyError):
        mesh.fiedler_profile()
    labels = mesh.refine(1, k=2)
    assert c.status == 0, c.message
    assert mesh.segment_count == c.count == 4
    np.testing.assert_array_equal(labels, c.face_labels)
    np.testing.assert_array_equal(mesh.labels("vertex"), c.vertex_labels)
    assert mesh.fiedler_profile(0).n_vertices > 0  # the refined segment's profile


@pytest.mark.parametrize("params", [{}, dict(k=4, weights="cotangent")],
                         ids=["k3", "k4-cotangent-ignored-for-gcf"])
def test_fiedler_with_gcf_weights_equals_the_c_api(run_c, params):
    """weights="gcf" after compute_gcf_metric: labels, Fiedler vector and profile, bit for bit."""
    from test_against_c import assert_same, to_c_keys

    params = dict(params, weights="gcf")
    v, f = knight()
    mesh = gcfseg.Mesh(v, f)
    mesh.compute_gcf_metric(**FAST)
    mesh.fiedler_segment(**params)
    gcf_keys = {f"gcf.{k}": value for k, value in c_keys(**FAST).items()}
    assert_same(mesh, run_c(v, f, **to_c_keys(params), **gcf_keys))


@pytest.mark.parametrize("params", [
    dict(iterations=0), dict(iterations=10), dict(initial_metric="dijkstra", iterations=5),
    dict(initial_metric="gps", iterations=0), dict(initial_metric="euclidean", iterations=3,
                                                   feature_weight=0.5, time_step=0.05)],
    ids=["heat-initial", "heat-10", "dijkstra-5", "gps-initial", "euclidean-feature"])
def test_gcf_distance_equals_the_c_api(run_c_gcf, params):
    v, f = knight()
    source = 123
    c = run_c_gcf(v, f, distance=source, **c_keys(**params))
    field = gcfseg.Mesh(v, f).gcf_distance(source, **params)
    assert c.status == 0, c.message
    assert field.dtype == np.float64 and field.shape == (v.shape[0],)
    np.testing.assert_array_equal(field, c.field)
    assert np.all(np.isfinite(field))


def test_the_metric_is_reused_and_does_not_change_the_labels():
    v, f = knight()
    mesh = gcfseg.Mesh(v, f)
    stages = []
    mesh.compute_gcf_metric(**FAST, progress=lambda x, s: stages.append(s))
    assert "gcf-flow" in stages or any("gcf" in s for s in stages), set(stages)
    again = []
    labels = mesh.gcf_segment(k=4, **FAST, progress=lambda x, s: again.append(s))
    # The stored metric is reused: no flow step reported the second time.
    assert not any("flow" in s for s in again), set(again)
    np.testing.assert_array_equal(labels, gcfseg.Mesh(v, f).gcf_segment(k=4, **FAST))
    # threads do not change the metric (nor the result).
    np.testing.assert_array_equal(
        labels, gcfseg.Mesh(v, f).gcf_segment(k=4, threads=1, **FAST))


def test_gcf_on_a_mesh_with_two_components():
    v, f = knight()
    v2 = np.vstack([v, v + np.array([10.0, 0.0, 0.0])])
    f2 = np.vstack([f, f + v.shape[0]])
    mesh = gcfseg.Mesh(v2, f2)
    labels = mesh.gcf_segment(k=2, **FAST)
    assert mesh.segment_count == 4
    assert set(labels[:len(f)]).isdisjoint(labels[len(f):])
    field = mesh.gcf_distance(0, iterations=0)
    assert np.all(np.isfinite(field[:v.shape[0]])) and np.all(np.isinf(field[v.shape[0]:]))


# -- the heat method against pymeshlab's geodesic distances -------------------------------------

def pymeshlab_geodesic(path, source):
    """MeshLab's geodesic distance from vertex `source` (its from-a-point filter) and its heat
    method from a selection of that one vertex (time factor m = 1, as ours)."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    p = ms.current_mesh().vertex_matrix()[source]
    ms.compute_scalar_by_geodesic_distance_from_given_point_per_vertex(
        startpoint=p, maxdistance=pymeshlab.PureValue(1e30))
    exact = ms.current_mesh().vertex_scalar_array().copy()
    ms.compute_selection_by_condition_per_vertex(condselect=f"(vi=={source})")
    assert ms.current_mesh().selected_vertex_number() == 1
    ms.compute_scalar_by_heat_geodesic_distance_from_selection_per_vertex(m=1)
    heat = ms.current_mesh().vertex_scalar_array().copy()
    return exact, heat


def relative_errors(ours, reference, diagonal):
    """Mean |ours - ref| / max(ref), the 95th percentile of it, and the correlation, over the
    vertices farther than 5 % of the bounding-box diagonal from the source (near it, the
    heat method's smoothing of the cone at the source dominates any relative figure)."""
    far = reference > 0.05 * diagonal
    err = np.abs(ours[far] - reference[far]) / reference.max()
    return float(err.mean()), float(np.percentile(err, 95)), float(np.corrcoef(ours, reference)[0, 1])


# Bounds: about 1.5x what was measured (in the comments; the test prints its figures). Against
# MeshLab's own heat method (same t = h^2) the fields agree to solver precision; against its
# geodesic filter (VCG's graph-based geodesic) the heat method is within 1-2 % on average.
HEAT_BOUNDS = (1e-6, 1e-6, 0.999999)  # measured: mean <= 3.3e-8, p95 <= 8.5e-8, max <= 1.1e-7
GEODESIC_BOUNDS = {
    # name: (mesh, source, (mean, p95 of |d - d_ref| / max d_ref, least correlation) against
    # MeshLab's geodesic filter)
    "knight-0": (KNIGHT, 0, (0.025, 0.064, 0.994)),  # measured 0.0169, 0.0424, 0.99595
    "bunny-1000": (BUNNY, 1000, (0.014, 0.029, 0.999)),  # measured 0.00935, 0.0192, 0.99941
    "bunny-100": (BUNNY, 100, (0.010, 0.022, 0.999)),  # measured 0.0065, 0.0149, 0.99950
    "bunny-3000": (BUNNY, 3000, (0.014, 0.028, 0.999)),  # measured 0.00959, 0.0185, 0.99953
}


@pytest.mark.parametrize("name", list(GEODESIC_BOUNDS))
def test_heat_method_distance_against_pymeshlab(name):
    path, source, geodesic_bounds = GEODESIC_BOUNDS[name]
    v, f = load_arrays(path)
    mesh = gcfseg.Mesh(v, f)
    ours = mesh.gcf_distance(source, initial_metric="heat", iterations=0)
    assert ours[source] == pytest.approx(0.0, abs=1e-9 * mesh.info().bbox_diagonal) or \
        ours[source] <= ours.min() + 1e-12
    exact, heat = pymeshlab_geodesic(path, source)
    diagonal = mesh.info().bbox_diagonal
    report = []
    for which, reference, bounds in (("geodesic filter", exact, geodesic_bounds),
                                     ("heat filter", heat, HEAT_BOUNDS)):
        mean, p95, corr = relative_errors(ours, reference, diagonal)
        report.append(f"{which}: mean {mean:.3g}, p95 {p95:.3g}, correlation {corr:.6f}")
        max_mean, max_p95, min_corr = bounds
        assert mean <= max_mean and p95 <= max_p95 and corr >= min_corr, (which, mean, p95, corr)
    worst = float(np.max(np.abs(ours - heat)) / heat.max())
    assert worst < 1e-6, worst  # everywhere, the source's neighbourhood included
    print(f"\n{name} ({v.shape[0]} vertices), source {source}, heat vs pymeshlab: "
          + "; ".join(report))


# -- errors -----------------------------------------------------------------------------------

def test_gcf_errors():
    v, f = knight()
    mesh = gcfseg.Mesh(v, f)
    # (A k above what the mesh allows is best effort, not an error.)
    with pytest.raises(gcfseg.InvalidArgumentError, match="sigma must be") as info:
        mesh.gcf_segment(sigma=-1.0, **FAST)
    assert info.value.status == 3
    with pytest.raises(gcfseg.InvalidArgumentError, match="source vertex 502 is out of range"):
        mesh.gcf_distance(502, iterations=0)
    # Names are checked by the binding (ValueError), values of the C enums by the library.
    with pytest.raises(ValueError, match="initial_metric='geodesic'"):
        mesh.gcf_segment(initial_metric="geodesic")
    with pytest.raises(ValueError, match="mode='fast'"):
        mesh.compute_gcf_metric(mode="fast")
    with pytest.raises(ValueError, match="iterations = -1"):
        mesh.gcf_segment(iterations=-1)
    for field, needle in (("initial_metric", "initial_metric = 9"), ("mode", "mode = 9")):
        p = L.GcfParams()
        check(L.lib.gcfseg_gcf_params_default_sized(ctypes.byref(p), ctypes.sizeof(p)))
        setattr(p, field, 9)
        for fn in (L.lib.gcfseg_gcf_segment, L.lib.gcfseg_compute_gcf_metric):
            with pytest.raises(gcfseg.InvalidArgumentError, match=needle):
                check(fn(mesh._handle, ctypes.byref(p)))
    with pytest.raises(gcfseg.NotReadyError):  # no failed call left a result
        mesh.labels()


def test_gcf_weights_are_not_ready_before_a_metric():
    mesh = gcfseg.Mesh(*knight())
    with pytest.raises(gcfseg.NotReadyError) as info:
        mesh.fiedler_segment(weights="gcf")
    assert info.value.status == 4 and "metric" in info.value.message.lower()
    mesh.gcf_distance(0, iterations=2)  # a distance field is no metric
    with pytest.raises(gcfseg.NotReadyError):
        mesh.fiedler_segment(weights="gcf")
    mesh.compute_gcf_metric(**FAST)
    assert mesh.fiedler_segment(k=3, weights="gcf").shape == (mesh.n_faces,)
    assert mesh.segment_count == 3


def test_exact_mode_over_the_memory_limit_is_too_large():
    mesh = gcfseg.Mesh(*knight())
    mesh.set_memory_limit(1 << 20)  # the knight's exact metric needs 8 * 502^2 = 2 MB
    with pytest.raises(gcfseg.TooLargeError, match="landmark mode") as info:
        mesh.compute_gcf_metric(mode="exact", iterations=1)
    assert info.value.status == 6
    mesh.compute_gcf_metric(mode="landmark", landmarks=8, iterations=1)  # fits


def test_gcf_cancel_by_the_callable_keeps_the_earlier_result():
    v, f = knight()
    mesh = gcfseg.Mesh(v, f)
    before = mesh.gcf_segment(k=3, **FAST)
    stages = []

    def stop_in_the_flow(fraction, stage):
        stages.append(stage)
        return "flow" not in stage

    with pytest.raises(gcfseg.CancelledError) as info:
        mesh.gcf_segment(k=4, mode="landmark", landmarks=24, iterations=30,
                         progress=stop_in_the_flow)
    assert info.value.status == 8 and "flow" in stages[-1]
    np.testing.assert_array_equal(mesh.labels(), before)
    with pytest.raises(gcfseg.CancelledError):
        mesh.gcf_distance(0, iterations=5, progress=lambda x, s: False)
    with pytest.raises(gcfseg.CancelledError):
        mesh.compute_gcf_metric(**FAST, progress=lambda x, s: False)
    np.testing.assert_array_equal(mesh.labels(), before)
    assert mesh.segment_count == 3


def test_progress_is_monotone_and_reaches_one():
    mesh = gcfseg.Mesh(*knight())
    reports = []
    mesh.gcf_segment(k=4, **FAST, progress=lambda x, s: reports.append((x, s)))
    fractions = [x for x, _ in reports]
    assert len(reports) > 10
    assert all(b >= a - 1e-6 for a, b in zip(fractions, fractions[1:])), fractions
    assert fractions[-1] == pytest.approx(1.0)


def test_sigint_cancels_a_gcf_metric():
    """Ctrl-C during the long computation: KeyboardInterrupt caused by CancelledError, the
    handler restored, the mesh usable."""
    v, f = knight()
    mesh = gcfseg.Mesh(v, f)
    in_flow = threading.Event()

    def progress(fraction, stage):
        if "flow" in stage:
            in_flow.set()

    def kill():
        in_flow.wait(30)
        os.kill(os.getpid(), signal.SIGINT)

    killer = threading.Thread(target=kill, daemon=True)
    killer.start()
    t = time.perf_counter()
    with pytest.raises(KeyboardInterrupt) as info:
        mesh.compute_gcf_metric(mode="exact", iterations=100, progress=progress)  # ~a minute
    killer.join(5)
    assert time.perf_counter() - t < 20
    assert isinstance(info.value.__cause__, gcfseg.CancelledError)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with pytest.raises(gcfseg.NotReadyError):
        mesh.fiedler_segment(weights="gcf")  # no metric was kept
    assert mesh.gcf_segment(k=2, **FAST).shape == (len(f),)


def test_two_threads_run_gcf_on_two_meshes():
    """The GIL is released during the C call: two threads give the serial results."""
    v, f = knight()
    params = dict(k=4, mode="landmark", landmarks=32, iterations=20, threads=1)
    serial = gcfseg.Mesh(v, f).gcf_segment(**params)
    results = [None, None]

    def work(i):
        results[i] = gcfseg.Mesh(v, f).gcf_segment(**params)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    beats = [time.perf_counter()]
    while any(th.is_alive() for th in threads):
        sum(range(2000))
        beats.append(time.perf_counter())
    for th in threads:
        th.join()
    for r in results:
        np.testing.assert_array_equal(r, serial)
    duration = beats[-1] - beats[0]
    if duration > 0.3:  # long enough to tell: the main thread was never blocked for long
        assert max(np.diff(beats)) < 0.5 * duration


def test_box_mesh_gcf():
    """The README's 12-vertex box: tiny meshes work (auto mode is exact there)."""
    mesh = gcfseg.Mesh(*box_mesh())
    labels = mesh.gcf_segment(k=2, iterations=5)
    assert labels.shape == (20,) and mesh.segment_count == 2
    # k-means on the symmetric box puts one middle-ring vertex alone in cluster 1, which then
    # labels no face (the GCF labelling does not merge faceless clusters, unlike Fiedler bands).
    assert set(mesh.labels("vertex")) == {0, 1}
