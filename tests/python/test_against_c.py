"""The binding gives exactly what the C API gives, and declares the C API as the header does.

Reference: tests/python/c_reference.c, compiled against include/gcfseg.h and linked with the
library the installed package bundles, run as a separate process on the same arrays (raw
binary files). A compiled C program was chosen over a second ctypes path because it checks
the one thing a second ctypes declaration could get wrong in the same way as the first: the
struct layouts and defaults are the C compiler's reading of the header, not ours.
"""

from __future__ import annotations

import ctypes
import inspect

import numpy as np
import pytest

import gcfseg
from gcfseg import _library as L

from conftest import box_mesh, data_meshes, load_arrays, mesh_id, sample_meshes, shared_meshes


# -- declarations against the header -----------------------------------------------------------

STRUCTS = {
    "gcfseg_mesh_stats": L.MeshStatsStruct,
    "gcfseg_fiedler_params": L.FiedlerParams,
    "gcfseg_fiedler_profile": L.FiedlerProfileStruct,
    "gcfseg_quality": L.QualityStruct,
    "gcfseg_fiedler_peaks": L.FiedlerPeaksStruct,
    "gcfseg_gcf_spectrum": L.GcfSpectrumStruct,
    "gcfseg_segment_mesh": L.SegmentMeshStruct,
    "gcfseg_boundaries": L.BoundariesStruct,
    "gcfseg_remesh_params": L.RemeshParams,
}


@pytest.mark.parametrize("c_name", sorted(STRUCTS))
def test_struct_layout_matches_the_header(c_layout, c_name):
    cls = STRUCTS[c_name]
    assert int(c_layout[f"sizeof.{c_name}"]) == ctypes.sizeof(cls)
    c_fields = [k.split(".", 1)[1] for k in c_layout if k.startswith(c_name + ".")]
    assert c_fields == [name for name, *_ in cls._fields_]
    for name, *_ in cls._fields_:
        offset, size = (int(x) for x in c_layout[f"{c_name}.{name}"].split())
        assert (getattr(cls, name).offset, getattr(cls, name).size) == (offset, size), name


def test_defaults_are_the_c_defaults(c_layout):
    d = gcfseg.FIEDLER_DEFAULTS
    assert d["k"] == int(c_layout["default.k"])
    assert d["window"] == float(c_layout["default.window"])
    assert gcfseg.WEIGHTS[d["weights"]] == int(c_layout["default.weights"])
    assert gcfseg.FILTERS[d["filter"]] == int(c_layout["default.filter"])
    assert d["split_connected"] == bool(int(c_layout["default.split_connected"]))
    assert d["thresholds"] is None and c_layout["default.n_thresholds"] == "0"
    sig = inspect.signature(gcfseg.Mesh.fiedler_segment).parameters
    for name in ("k", "window", "weights", "thresholds", "split_connected", "filter"):
        assert sig[name].default == d[name], name
    refine = inspect.signature(gcfseg.Mesh.refine).parameters
    for name in ("window", "weights", "split_connected", "filter"):
        assert refine[name].default == d[name], name


def test_constants_match_the_header(c_layout):
    assert gcfseg.NO_LABEL == int(c_layout["const.GCFSEG_NO_LABEL"])
    assert L.ABI_VERSION == int(c_layout["const.GCFSEG_ABI_VERSION"]) == gcfseg.abi_version()
    assert gcfseg.WEIGHTS == {"unit": int(c_layout["const.GCFSEG_WEIGHTS_UNIT"]),
                              "cotangent": int(c_layout["const.GCFSEG_WEIGHTS_COTANGENT"]),
                              "gcf": int(c_layout["const.GCFSEG_WEIGHTS_GCF"])}
    assert gcfseg.FILTERS == {
        "absolute_then_average": int(c_layout["const.GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE"]),
        "average_then_absolute": int(c_layout["const.GCFSEG_FILTER_AVERAGE_THEN_ABSOLUTE"])}
    assert c_layout["version"] == gcfseg.library_version() == gcfseg.__version__
    assert sorted(gcfseg.ERRORS_BY_STATUS) == list(range(1, 11))


# -- results against the C API ----------------------------------------------------------------

def python_run(v, f, refine=None, refine_k=2, **params):
    """The binding's run, returning what c_reference writes (or the raised error)."""
    mesh = gcfseg.Mesh(v, f)
    try:
        mesh.fiedler_segment(**params)
        if refine is not None:
            mesh.refine(refine, k=refine_k, **{k: v for k, v in params.items()
                                              if k not in ("k", "thresholds")})
    except gcfseg.GcfsegError as e:
        return e
    return mesh


def to_c_keys(params, refine=None, refine_k=2):
    keys = {}
    for name, value in params.items():
        if name == "weights":
            keys["weights"] = gcfseg.WEIGHTS[value]
        elif name == "filter":
            keys["filter"] = gcfseg.FILTERS[value]
        elif name == "split_connected":
            keys["split"] = int(value)
        else:
            keys[name] = value
    if refine is not None:
        keys["refine"], keys["refine_k"] = refine, refine_k
    return keys


def assert_same(py, c):
    """Everything the C API reports equals what the binding reports, bit for bit."""
    if isinstance(py, gcfseg.GcfsegError):
        assert c.status == py.status, (c.status, c.message, py)
        assert c.message == py.message
        return
    assert c.status == 0, c.message
    info = py.info()
    for key, value in c.info.items():
        assert getattr(info, key) == value, key
    assert py.segment_count == c.count
    np.testing.assert_array_equal(py.labels("vertex"), c.vertex_labels)
    np.testing.assert_array_equal(py.labels("face"), c.face_labels)
    np.testing.assert_array_equal(py.fiedler_vector(), c.fiedler)  # NaNs compare equal
    assert py.fiedler_component_count == len(c.profiles)
    for i, cp in enumerate(c.profiles):
        p = py.fiedler_profile(i)
        assert p.component == i
        for key, value in cp.items():
            got = getattr(p, key)
            if isinstance(value, np.ndarray):
                assert got.dtype == value.dtype.newbyteorder("="), key
                np.testing.assert_array_equal(got, value, err_msg=key)
            else:
                assert got == value or (np.isnan(got) and np.isnan(value)), key


SMALL = data_meshes()
LARGE = shared_meshes() + sample_meshes()

PARAM_SETS = {
    "defaults": {},
    "k5-cotangent": dict(k=5, weights="cotangent"),
    "k4-avgabs-split-window": dict(k=4, filter="average_then_absolute", split_connected=True,
                                   window=0.08),
    "k2-window-small": dict(k=2, window=0.01),
    "k0-automatic": dict(k=0),
    "window-error": dict(window=1.0),
    "gcf-weights-error": dict(weights="gcf"),
}


@pytest.mark.parametrize("params", list(PARAM_SETS.values()), ids=list(PARAM_SETS))
@pytest.mark.parametrize("path", SMALL, ids=[mesh_id(p) for p in SMALL])
def test_small_meshes_equal_the_c_api(run_c, path, params):
    v, f = load_arrays(path)
    assert_same(python_run(v, f, **params), run_c(v, f, **to_c_keys(params)))


@pytest.mark.parametrize("params", [{}, dict(k=4, weights="cotangent")],
                         ids=["defaults", "k4-cotangent"])
@pytest.mark.parametrize("path", LARGE, ids=[mesh_id(p) for p in LARGE])
def test_shared_and_sample_meshes_equal_the_c_api(run_c, path, params):
    v, f = load_arrays(path)
    assert_same(python_run(v, f, **params), run_c(v, f, **to_c_keys(params)))


@pytest.mark.parametrize("path", SMALL + sample_meshes()[:2],
                         ids=[mesh_id(p) for p in SMALL + sample_meshes()[:2]])
def test_interactive_thresholds_equal_the_c_api(run_c, path):
    v, f = load_arrays(path)
    first = gcfseg.Mesh(v, f)
    first.fiedler_segment(k=1)  # k = 1 works on every mesh: only the profile is needed
    s = first.fiedler_profile(0).sorted
    thresholds = [s[len(s) // 4], s[len(s) // 2], s[(3 * len(s)) // 4]]
    params = dict(thresholds=thresholds)
    assert_same(python_run(v, f, **params), run_c(v, f, **to_c_keys(params)))
    bad = dict(thresholds=thresholds[::-1])  # decreasing: rejected by both alike
    py = python_run(v, f, **bad)
    assert isinstance(py, gcfseg.InvalidArgumentError)
    assert_same(py, run_c(v, f, **to_c_keys(bad)))


@pytest.mark.parametrize("path", SMALL + sample_meshes()[:2],
                         ids=[mesh_id(p) for p in SMALL + sample_meshes()[:2]])
@pytest.mark.parametrize("segment", [0, 1])
def test_refinement_equals_the_c_api(run_c, path, segment):
    v, f = load_arrays(path)
    params = dict(k=3)
    py = python_run(v, f, refine=segment, refine_k=2, **params)
    assert_same(py, run_c(v, f, **to_c_keys(params, refine=segment, refine_k=2)))


def test_the_shared_mesh_collection_is_there():
    """Reports (as a skip) when ../shared/meshes is missing, so that its absence is seen."""
    from conftest import SHARED_DIR

    if not shared_meshes():
        pytest.skip(f"no shared meshes at {SHARED_DIR}: only tests/data and pymeshlab's used")


def test_readme_box_equals_the_c_api(run_c):
    v, f = box_mesh()
    for params in ({}, dict(k=2), dict(k=2, weights="cotangent"), dict(k=13)):
        assert_same(python_run(v, f, **params), run_c(v, f, **to_c_keys(params)))


def test_any_dtype_gives_the_same_result(run_c):
    v, f = load_arrays(data_meshes()[0])
    reference = run_c(v, f)
    variants = [
        (v.astype(np.float32).astype(np.float64), f.astype(np.uint64)),
        (np.asfortranarray(v), f.astype(np.int16 if f.max() < 2**15 else np.int64)),
        (v.tolist(), f.tolist()),
        (v[::-1][::-1], f.astype(np.float64)),
    ]
    for vv, ff in variants:
        mesh = gcfseg.Mesh(vv, ff)
        mesh.fiedler_segment()
        if np.array_equal(np.asarray(vv, dtype=np.float64), v):
            np.testing.assert_array_equal(mesh.labels("face"), reference.face_labels)
        assert mesh.vertices.flags.c_contiguous and mesh.vertices.dtype == np.float64
        assert mesh.faces.flags.c_contiguous and mesh.faces.dtype == np.uint32
    # float32 input: converted to float64, identical to the C API on the float64 values.
    v32 = v.astype(np.float32)
    mesh = gcfseg.Mesh(v32, f)
    mesh.fiedler_segment()
    np.testing.assert_array_equal(mesh.labels("face"), run_c(v32.astype(np.float64), f).face_labels)
