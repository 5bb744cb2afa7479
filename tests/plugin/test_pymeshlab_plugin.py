"""gcfseg's MeshLab 2025.07 plugin through pymeshlab: pymeshlab.load_plugin loads it, every filter
runs on meshes pymeshlab loaded, and the face and vertex quality it writes must equal what the C
API gives (gcfseg's Python binding, on the very libgcfseg.so beside the plugin) for the arrays
pymeshlab holds: ms.current_mesh().vertex_matrix() and face_matrix() are MeshLab's double
positions and its faces, exactly what the plugin passes to gcfseg_mesh_new. Bad parameters and
hostile meshes must raise pymeshlab.PyMeshLabException with gcfseg's message, and the process
must go on.

    GCFSEG_PYMESHLAB_PLUGIN=build/meshlab2025-plugin/libfilter_gcfseg.so \\
    GCFSEG_LIBRARY=build/meshlab2025-plugin/libgcfseg.so PYTHONPATH=bindings/python/src \\
        .venv/bin/python -m pytest tests/plugin/test_pymeshlab_plugin.py

(tests/run_pymeshlab_plugin_tests.sh builds the plugin and runs this.) MeshLab stores a float
parameter as a C float, so the references get float32-rounded values (f32).
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pymeshlab

import gcfseg

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
KNIGHT = DATA / "decimated-knight.off"  # 502 vertices, 1000 faces: GCF's exact metric in seconds
BUNNY = DATA / "bunny.off"

FIEDLER = "compute_segmentation_fiedler"
REFINE = "compute_segmentation_fiedler_refine_selected"
VECTOR = "compute_scalar_by_fiedler_vector_per_vertex"
GCF = "compute_segmentation_gcf"
DISTANCE = "compute_scalar_by_gcf_distance_per_vertex"
FILTERS = (FIEDLER, REFINE, VECTOR, GCF, DISTANCE)
# The default window and time step as MeshLab holds them (float32).
WINDOW = float(np.float32(0.05))
TIME_STEP = float(np.float32(0.01))


def f32(value):
    """A float parameter as MeshLab keeps it (FloatValue holds a C float)."""
    return float(np.float32(value))


@pytest.fixture(scope="session", autouse=True)
def plugin():
    path = os.environ.get("GCFSEG_PYMESHLAB_PLUGIN")
    assert path, "set GCFSEG_PYMESHLAB_PLUGIN to the built libfilter_gcfseg.so (build-2025.sh prints it)"
    library = os.environ.get("GCFSEG_LIBRARY")
    assert library and Path(library).resolve() == (Path(path).parent / "libgcfseg.so").resolve(), (
        "GCFSEG_LIBRARY must be the libgcfseg.so beside the plugin, so that the reference is the "
        "library the plugin runs")
    pymeshlab.load_plugin(path)
    return path


# pymeshlab 2025.7 (any filter, its own too): after a filter raises, the plugins log into the
# MeshSet that was current then, even from other MeshSets, and once that MeshSet is freed, into
# freed memory (valgrind: GLLogStream::log on a freed block; the next load can crash). So every
# MeshSet made here lives until the end, and the log is read in processes of their own (logged()).
KEEP = []


def meshset():
    KEEP.append(pymeshlab.MeshSet())
    return KEEP[-1]


def loaded(path=KNIGHT):
    ms = meshset()
    ms.load_new_mesh(str(path))
    return ms


def reference(ms):
    """The C API's mesh on the arrays pymeshlab holds (the plugin's input, exactly)."""
    m = ms.current_mesh()
    return gcfseg.Mesh(m.vertex_matrix(), m.face_matrix())


def as_quality(labels):
    """Labels as the plugin writes them to quality: the id, -1 for GCFSEG_NO_LABEL."""
    labels = np.asarray(labels)
    return np.where(labels == gcfseg.NO_LABEL, -1.0, labels.astype(np.float64))


def assert_labels_equal(ms, ref):
    m = ms.current_mesh()
    fq, vq = m.face_scalar_array(), m.vertex_scalar_array()
    np.testing.assert_array_equal(fq, as_quality(ref.labels("face")))
    np.testing.assert_array_equal(vq, as_quality(ref.labels("vertex")))
    # The colour per segment: as many face colours as segments.
    colours = {tuple(c) for c in np.round(m.face_color_matrix(), 6)}
    assert len(colours) == ref.segment_count
    return ref.segment_count


# ---- every filter against the C API ------------------------------------------------------

@pytest.mark.parametrize("options", [
    dict(k=3),
    dict(k=4, weights="cotangent", window=0.03),
    dict(k=2, filter="average_then_absolute", split_connected=True),
    dict(k=5, weights=1),  # an enum by its position works too
], ids=repr)
def test_fiedler_segmentation_equals_c_api(options):
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(FIEDLER, **options)
    weights = options.get("weights", "unit")
    ref.fiedler_segment(options["k"], window=f32(options.get("window", 0.05)),
                        weights=["unit", "cotangent", "gcf"][weights] if isinstance(weights, int) else weights,
                        filter=options.get("filter", "absolute_then_average"),
                        split_connected=options.get("split_connected", False))
    assert assert_labels_equal(ms, ref) >= options["k"]


def test_fiedler_gcf_weights_equal_c_api():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=3, weights="gcf")
    ref.compute_gcf_metric()  # the default GCF parameters, as the filter does
    ref.fiedler_segment(3, window=WINDOW, weights="gcf")
    assert_labels_equal(ms, ref)


LOGGED = """
import sys, json, pymeshlab
pymeshlab.load_plugin(sys.argv[1])
ms = pymeshlab.MeshSet()
ms.load_new_mesh(sys.argv[2])
ms.set_verbosity(True)
ms.apply_filter(sys.argv[3], **json.loads(sys.argv[4]))
"""


def logged(name, path=KNIGHT, **options):
    """MeshLab's log of one filter applied in a fresh process (pymeshlab prints it to stderr
    with set_verbosity)."""
    run = subprocess.run([sys.executable, "-c", LOGGED, os.environ["GCFSEG_PYMESHLAB_PLUGIN"], str(path),
                          name, json.dumps(options)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return run.stdout + run.stderr


def test_fiedler_automatic_k_is_logged():
    """k = 0: the automatic k per component, as the C API chooses it, with the evidence in the log."""
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=0, weights="cotangent")
    log = logged(FIEDLER, k=0, weights="cotangent")
    ref.fiedler_segment(0, window=WINDOW, weights="cotangent")
    peaks = ref.fiedler_peaks(0)
    assert peaks.automatic_k == ref.segment_count
    assert (f"gcfseg: Fiedler component 0: automatic k = {peaks.automatic_k}, "
            f"peak rule k = {peaks.peak_rule_k}; peak prominences") in log, log
    assert f"Fiedler segmentation: {ref.segment_count} segments" in log, log
    assert_labels_equal(ms, ref)


def test_fiedler_explicit_thresholds():
    ms = loaded()
    ref = reference(ms)
    ref.fiedler_segment(1)
    values = [float(v) for v in np.quantile(ref.fiedler_vector(), [0.3, 0.7])]
    text = f"{values[0]!r}, {values[1]!r}"  # repr: the shortest text that reads back to the double
    ms.apply_filter(FIEDLER, thresholds=text)
    ref.fiedler_segment(3, window=WINDOW, thresholds=values)
    assert assert_labels_equal(ms, ref) == 3


def test_refine_selected_segment_equals_c_api():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=3)
    ref.fiedler_segment(3, window=WINDOW)
    segment = int(np.argmax(np.bincount(ref.labels("face"))))  # the largest segment
    ms.apply_filter("compute_selection_by_condition_per_face", condselect=f"fq == {segment}")
    assert ms.current_mesh().selected_face_number() == np.count_nonzero(ref.labels("face") == segment)
    ms.apply_filter(REFINE, k=2, weights="cotangent")
    ref.refine(segment, 2, window=WINDOW, weights="cotangent")
    assert assert_labels_equal(ms, ref) == 4


def test_refine_needs_a_segmentation_and_a_selection():
    ms = loaded()
    # No segmentation in this MeshSet; the plugin's segmentation of an earlier MeshSet's mesh
    # with the same id (and geometry) is not this one's.
    with pytest.raises(pymeshlab.PyMeshLabException, match="gcfseg: this mesh (has no gcfseg segmentation "
                       "to refine|does not show its last gcfseg segmentation)"):
        ms.apply_filter(REFINE)
    ms.apply_filter(FIEDLER, k=3)
    with pytest.raises(pymeshlab.PyMeshLabException, match="gcfseg: no face is selected"):
        ms.apply_filter(REFINE)
    ms.apply_filter("set_selection_all")
    with pytest.raises(pymeshlab.PyMeshLabException, match="belong to segments 0, 1, 2: select faces of one segment only"):
        ms.apply_filter(REFINE)
    # Another filter overwrote the face quality: the segmentation is no longer what the mesh shows.
    ms.apply_filter("compute_scalar_by_function_per_face", q="1")
    ms.apply_filter("compute_selection_by_condition_per_face", condselect="fi < 10")
    with pytest.raises(pymeshlab.PyMeshLabException, match="does not show its last gcfseg segmentation"):
        ms.apply_filter(REFINE)
    # A segmentation in another MeshSet of the same mesh does not count for this one.
    other = loaded()
    assert other.current_mesh().id() == ms.current_mesh().id()
    other.apply_filter(FIEDLER, k=4)
    ms.apply_filter(FIEDLER, k=3)
    ms.apply_filter("compute_selection_by_condition_per_face", condselect="fq == 0")
    other.apply_filter(FIEDLER, k=5)
    with pytest.raises(pymeshlab.PyMeshLabException, match="does not show its last gcfseg segmentation"):
        ms.apply_filter(REFINE)


def test_homogenised_fiedler_segmentation_equals_c_api():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=4, weights="cotangent", homogenise=True)
    ref.fiedler_segment_homogenised(4, window=WINDOW, weights="cotangent")
    assert_labels_equal(ms, ref)


def test_segment_layers_are_the_c_api_segment_meshes():
    """segment_layers: one new layer per segment, holding gcfseg_get_segment_mesh's vertices and faces."""
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(GCF, k=3, mode="landmark", landmarks=32, iterations=30, segment_layers=True)
    ref.gcf_segment(3, mode="landmark", landmarks=32, iterations=30, time_step=TIME_STEP)
    assert ms.mesh_number() == 1 + ref.segment_count
    for segment in range(ref.segment_count):
        layer = ms.mesh(1 + segment)
        part = ref.segment_mesh(segment)
        assert layer.label() == f"segment {segment}"
        np.testing.assert_array_equal(layer.vertex_matrix(), part.vertices)
        np.testing.assert_array_equal(layer.face_matrix(), part.faces)
    ms.set_current_mesh(0)
    assert_labels_equal(ms, ref)


def test_fiedler_vector_equals_c_api():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(VECTOR, weights="cotangent")
    ref.fiedler_segment(1, weights="cotangent")
    np.testing.assert_array_equal(ms.current_mesh().vertex_scalar_array(), ref.fiedler_vector())


@pytest.mark.parametrize("options", [
    dict(k=4, mode="exact", iterations=20),
    dict(k=3, mode="landmark", landmarks=32, iterations=30, time_step=0.02, initial_metric="dijkstra"),
    dict(k=3, mode="exact", iterations=10, split_connected=True, sigma=0.05),
], ids=repr)
def test_gcf_segmentation_equals_c_api(options):
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(GCF, **options)
    expected = dict(options)
    expected.setdefault("time_step", 0.01)
    for name in ("time_step", "sigma"):
        if name in expected:
            expected[name] = f32(expected[name])
    ref.gcf_segment(expected.pop("k"), **expected)
    assert assert_labels_equal(ms, ref) >= options["k"]


def test_gcf_automatic_k_is_logged():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(GCF, k=0, mode="exact", iterations=20)
    log = logged(GCF, k=0, mode="exact", iterations=20)
    ref.gcf_segment(0, mode="exact", iterations=20, time_step=TIME_STEP)
    spectrum = ref.gcf_spectrum(0)
    assert spectrum.automatic_k == ref.segment_count and spectrum.k >= spectrum.automatic_k
    assert re.search(rf"gcfseg: GCF component 0 \(\d+ vertices\): k = {spectrum.k}, "
                     rf"automatic k = {spectrum.automatic_k}, eigengap k = {spectrum.eigengap_k};",
                     log), log
    assert_labels_equal(ms, ref)


def test_a_clamped_k_is_a_warning_in_the_log():
    """Best effort: a k above what the mesh allows is clamped, the filter succeeds, the log warns."""
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=60)
    with pytest.warns(gcfseg.GcfsegWarning):
        ref.fiedler_segment(60, window=WINDOW)
    assert ref.segment_count < 60
    assert_labels_equal(ms, ref)
    assert "gcfseg: warning: k = 60 is more than the mesh allows" in logged(FIEDLER, k=60)


def test_homogenised_gcf_segmentation_equals_c_api():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(GCF, k=3, mode="landmark", landmarks=32, iterations=20, homogenise=True)
    ref.gcf_segment_homogenised(3, mode="landmark", landmarks=32, iterations=20, time_step=TIME_STEP)
    assert_labels_equal(ms, ref)


def test_gcf_distance_equals_c_api():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(DISTANCE, vertex=17, iterations=25, initial_metric="heat")
    field = ref.gcf_distance(17, iterations=25, initial_metric="heat", time_step=TIME_STEP)
    np.testing.assert_array_equal(ms.current_mesh().vertex_scalar_array(),
                                  np.where(np.isfinite(field), field, -1.0))


def test_gcf_distance_source_is_the_first_selected_vertex():
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter("compute_selection_by_condition_per_vertex", condselect="vi == 40 || vi == 90")
    ms.apply_filter(DISTANCE, vertex=0, iterations=0, colour_by_quality=False)
    np.testing.assert_array_equal(ms.current_mesh().vertex_scalar_array(),
                                  ref.gcf_distance(40, iterations=0, time_step=TIME_STEP))


def test_a_cached_gcf_metric_gives_the_c_api_labels_for_another_k():
    """Another k on the unchanged mesh reuses the metric (fast); the labels still equal the C API's."""
    ms = loaded()
    ref = reference(ms)
    ms.apply_filter(GCF, k=3, mode="exact", iterations=20)
    ms.apply_filter(GCF, k=5, mode="exact", iterations=20)
    ref.gcf_segment(5, mode="exact", iterations=20, time_step=TIME_STEP)
    assert_labels_equal(ms, ref)


# ---- errors: gcfseg's message as a PyMeshLabException, and the process goes on ----------

@pytest.mark.parametrize("name, options, message", [
    (FIEDLER, dict(window=1.5), "gcfseg: Fiedler segmentation: invalid argument: window must be a fraction of the vertex count in (0, 1), got 1.5"),
    (FIEDLER, dict(k=-1), "gcfseg: k must be at least 0, got -1"),
    (FIEDLER, dict(thresholds="0.1, abc"), 'gcfseg: threshold "abc" is not a number'),
    (FIEDLER, dict(thresholds="0.2, 0.1"), "gcfseg: Fiedler segmentation: invalid argument"),
    (FIEDLER, dict(window=float("nan")), "gcfseg: Fiedler segmentation: invalid argument: window"),
    (FIEDLER, dict(weights="gcf", homogenise=True), "gcfseg: homogenised Fiedler segmentation: invalid argument"),
    (FIEDLER, dict(homogenise=True, target_edge_length=-1.0), "gcfseg: homogenised Fiedler segmentation: invalid argument"),
    (GCF, dict(iterations=-3), "gcfseg: iterations must be at least 0, got -3"),
    (GCF, dict(time_step=0.0), "gcfseg: GCF segmentation: invalid argument"),
    (GCF, dict(flow_vertices=50, mode="landmark"), "gcfseg: GCF segmentation: invalid argument"),
    (GCF, dict(sigma=-1.0), "gcfseg: GCF segmentation: invalid argument"),
    (DISTANCE, dict(vertex=5000), "gcfseg: no vertex is selected and vertex index 5000 is out of range: the mesh has 502 vertices"),
], ids=lambda v: v if isinstance(v, str) and not v.startswith("gcfseg") else None)
def test_bad_parameter_raises_our_message_and_the_process_lives(name, options, message):
    ms = loaded()
    before = ms.current_mesh().vertex_matrix().copy()
    with pytest.raises(pymeshlab.PyMeshLabException) as error:
        ms.apply_filter(name, **options)
    assert message in str(error.value)
    np.testing.assert_array_equal(ms.current_mesh().vertex_matrix(), before)
    ms.apply_filter(FIEDLER, k=2)  # still alive, and the next filter works
    assert set(np.unique(ms.current_mesh().face_scalar_array())) == {0.0, 1.0}


def test_an_unknown_enum_choice_is_pymeshlabs_error():
    ms = loaded()
    with pytest.raises(pymeshlab.InvalidEnumException, match="'unit'; 'cotangent'; 'gcf'"):
        ms.apply_filter(FIEDLER, weights="laplace")


def hostile(vertices, faces):
    ms = meshset()
    ms.add_mesh(pymeshlab.Mesh(np.asarray(vertices, np.float64), np.asarray(faces, np.int32)))
    return ms


TETRAHEDRON = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


@pytest.mark.parametrize("coordinate", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("name", FILTERS[:1] + FILTERS[2:])
def test_non_finite_coordinates_are_rejected(name, coordinate):
    vertices = np.array(TETRAHEDRON[0], float)
    vertices[2, 1] = coordinate
    ms = hostile(vertices, TETRAHEDRON[1])
    with pytest.raises(pymeshlab.PyMeshLabException,
                       match=r"gcfseg: the mesh was rejected: invalid mesh: vertex 2 has a non-finite coordinate"):
        ms.apply_filter(name)
    ms.add_mesh(pymeshlab.Mesh(np.array(TETRAHEDRON[0], float), np.array(TETRAHEDRON[1], np.int32)))
    ms.apply_filter(FIEDLER, k=1)  # the process lives


def test_degenerate_faces_are_what_the_c_api_makes_of_them():
    """Repeated indices and zero-area faces are legal input: counted degenerate, segmented as the C API does."""
    vertices = np.array(TETRAHEDRON[0] + [[2, 2, 2], [3, 3, 3]], float)
    faces = TETRAHEDRON[1] + [[1, 1, 2], [3, 3, 3], [0, 4, 5]]
    ms = hostile(vertices, faces)
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=1)
    ref.fiedler_segment(1, window=WINDOW)
    assert_labels_equal(ms, ref)


def test_out_of_range_faces_never_reach_the_plugin():
    """pymeshlab refuses a face index past the vertices itself when it makes a mesh of arrays.
    (Its OFF reader does not, and corrupts its own memory computing normals on load: no test
    can load such a file; the plugin turns a face on no vertex of the mesh into one the C API
    rejects.)"""
    with pytest.raises(pymeshlab.PyMeshLabException, match="bad vertex index 7"):
        pymeshlab.Mesh(np.array(TETRAHEDRON[0], float), np.array([[0, 1, 7]], np.int32))


def test_empty_and_faceless_meshes_are_refused():
    with pytest.raises(pymeshlab.PyMeshLabException, match="requires at least one mesh"):
        meshset().apply_filter(FIEDLER)
    points = meshset()
    points.add_mesh(pymeshlab.Mesh(np.random.default_rng(1).random((10, 3))))
    for name in FILTERS:
        with pytest.raises(pymeshlab.PyMeshLabException, match="does not have Any Faces"):
            points.apply_filter(name)
    # Faces that use only some vertices: the others get no label (quality -1).
    ms = hostile(TETRAHEDRON[0] + [[5, 5, 5]], TETRAHEDRON[1])
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=1)
    ref.fiedler_segment(1, window=WINDOW)
    assert ms.current_mesh().vertex_scalar_array()[4] == -1.0
    assert_labels_equal(ms, ref)


def test_the_bunny_segments():
    """A larger mesh with boundaries (the bunny has holes) through the whole path."""
    ms = loaded(BUNNY)
    ref = reference(ms)
    ms.apply_filter(FIEDLER, k=4, weights="cotangent")
    ref.fiedler_segment(4, window=WINDOW, weights="cotangent")
    assert assert_labels_equal(ms, ref) >= 4


# ---- what pymeshlab lists -----------------------------------------------------------------

LISTING = """
import sys, pymeshlab
pymeshlab.load_plugin(sys.argv[1])
def section(name):
    print("\\n@@@ " + name, flush=True)
section("filter_list"); print("\\n".join(pymeshlab.filter_list()))
section("print_filter_list"); pymeshlab.print_filter_list()
section("print_plugin_filter_list"); pymeshlab.print_plugin_filter_list("FilterGcfseg")
for name in sys.argv[2:]:
    section("parameters " + name); pymeshlab.print_filter_parameter_list(name)
section("search geodesic curvature flow"); pymeshlab.search("geodesic curvature flow")
section("search divide and conquer"); pymeshlab.search("Divide and conquer")
"""


@pytest.fixture(scope="module")
def listing(plugin):
    """What pymeshlab prints about the filters, section by section, in a process of its own (its
    C++ side prints to std::cout, which only a process's exit reliably flushes)."""
    run = subprocess.run([sys.executable, "-c", LISTING, plugin, *FILTERS], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    sections = {}
    for part in run.stdout.split("\n@@@ ")[1:]:
        title, _, body = part.partition("\n")
        sections[title] = body
    return sections


def test_filters_are_listed(listing):
    for name in FILTERS:
        assert name in listing["filter_list"].split()
        assert name in listing["print_filter_list"].split()
        assert name in listing["print_plugin_filter_list"].split()


# pymeshlab lists parameters with their Python type and default (it prints no descriptions).
PARAMETERS = {
    FIEDLER: ["k : int = 3", "window : float = 0.05", "weights : str = 'unit'",
              "filter : str = 'absolute_then_average'", "split_connected : bool = False",
              "thresholds : str = ''", "segment_layers : bool = False", "homogenise : bool = False",
              "target_edge_length : float = 0"],
    REFINE: ["k : int = 2", "weights : str = 'unit'", "thresholds : str = ''"],
    VECTOR: ["weights : str = 'unit'", "colour_by_quality : bool = True"],
    GCF: ["k : int = 0", "initial_metric : str = 'heat'", "iterations : int = 100",
          "time_step : float = 0.01", "feature_weight : float = 0", "mode : str = 'auto'",
          "landmarks : int = 0", "flow_vertices : int = 0", "sigma : float = 0",
          "split_connected : bool = False", "segment_layers : bool = False",
          "homogenise : bool = False", "target_edge_length : float = 0"],
    DISTANCE: ["vertex : int = 0", "initial_metric : str = 'heat'", "iterations : int = 100",
               "colour_by_quality : bool = True"],
}


@pytest.mark.parametrize("name", FILTERS)
def test_parameters_are_listed_with_defaults(name, listing):
    out = listing["parameters " + name]
    for line in PARAMETERS[name]:
        assert line in out, out


def test_search_finds_the_filters_by_their_documentation(listing):
    """pymeshlab.search looks into the filters' descriptions: words found only there find ours."""
    out = listing["search geodesic curvature flow"]
    assert GCF in out and DISTANCE in out, out
    assert REFINE in listing["search divide and conquer"]
