"""The gcfseg MeshLab plugin through meshlabserver: each filter runs from an .mlx script on real
meshes, the PLY that meshlabserver writes is read back with pymeshlab, and its face and vertex
quality must equal the labels (or the Fiedler vector, or the GCF distance) that the C API gives
for the same arrays and parameters (the GCF functions by ctypes, tests/plugin/gcf_reference.py,
until the binding has them; the homogenised segmentations and the segment meshes of the layers
through the binding). Bad meshes and bad parameters must end in gcfseg's error message and a normal
exit of meshlabserver, never a crash.

    .venv/bin/python tests/plugin/check_meshlabserver.py MESHLABSERVER WORKDIR

Prints one line per check and "N passed, N failed" at the end; exits 1 when any check failed.
GCFSEG_PLUGIN_ONLY=REGEX runs only the checks whose name matches (while working on one filter).

Why the PLY's arrays are the reference's input: MeshLab stores float positions, meshlabserver
writes them to binary PLY unchanged, and the C API widens floats to doubles, so
`gcfseg.Mesh(float32 positions of the PLY, faces of the PLY)` gets exactly what the plugin
passed to gcfseg_mesh_new_float.
"""

import inspect
import os
import re
import subprocess
import sys
import time
import traceback
import warnings
from pathlib import Path

import numpy as np
import pymeshlab

import gcfseg
import gcf_reference as gcf

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
SHARED = ROOT.parent / "shared" / "meshes"
SAMPLES = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes"

SERVER = sys.argv[1]
WORK = Path(sys.argv[2])
SEGMENT = "Fiedler Segmentation (gcfseg)"
REFINE = "Refine Selected Segment (gcfseg Fiedler)"
VECTOR = "Fiedler Vector to Vertex Quality (gcfseg)"
GCF_SEGMENT = "GCF Segmentation (gcfseg)"
GCF_DISTANCE = "GCF Distance from Vertex to Vertex Quality (gcfseg)"
WEIGHTS = ("unit", "cotangent", "gcf")
FIEDLER_STAGES = ("laplacian", "labels")
# GCF segmentation's last stage shown by meshlabserver is k-means ("labels" comes at the same 100%).
GCF_STAGES = ("gcf-flow", "k-means")
FILTERS = ("absolute_then_average", "average_then_absolute")

results = {"passed": 0, "failed": 0}


# ---- .mlx scripts: meshlabserver needs every parameter, enums with their cardinality ----

def param(kind, name, value, **extra):
    attrs = "".join(f' {key}="{val}"' for key, val in extra.items())
    return f'  <Param type="{kind}" name="{name}" value="{value}"{attrs}/>\n'


def enum(name, value, count):
    choices = {f"enum_val{i}": f"choice {i}" for i in range(count)}
    return param("RichEnum", name, value, enum_cardinality=count, **choices)


def flag(name, value):
    return param("RichBool", name, "true" if value else "false")


def homogenise_params(homogenise, target):
    return flag("homogenise", homogenise) + param("RichFloat", "targetEdgeLength", target)


def fiedler_filter(name, k=3, window=0.05, weights="unit", profile="absolute_then_average",
                   split=False, thresholds="", layers=False, homogenise=False, target=0.0):
    return (f' <filter name="{name}">\n'
            + param("RichInt", "k", k)
            + param("RichFloat", "window", window)
            # The refine filter offers no GCF weights (the library does not refine with them).
            + enum("weights", WEIGHTS.index(weights), 2 if name == REFINE else len(WEIGHTS))
            + enum("profileFilter", FILTERS.index(profile), 2)
            + flag("splitConnected", split)
            + param("RichString", "thresholds", thresholds)
            + flag("segmentLayers", layers)
            # Refining cuts this mesh's own segment: it has no homogenise option.
            + ("" if name == REFINE else homogenise_params(homogenise, target))
            + " </filter>\n")


def vector_filter(weights="unit", colour=True):
    return (f' <filter name="{VECTOR}">\n' + enum("weights", WEIGHTS.index(weights), len(WEIGHTS))
            + flag("colourByQuality", colour) + " </filter>\n")


def flow_params(initial_metric, iterations, time_step, feature_weight):
    return (enum("initialMetric", gcf.INITIAL_METRICS.index(initial_metric), len(gcf.INITIAL_METRICS))
            + param("RichInt", "iterations", iterations)
            + param("RichFloat", "timeStep", time_step)
            + param("RichFloat", "featureWeight", feature_weight))


def gcf_filter(k=4, initial_metric="heat", mode="landmark", landmarks=0, flow_vertices=0, iterations=100,
               time_step=0.01, sigma=0.0, feature_weight=0.0, split=False, layers=False,
               homogenise=False, target=0.0):
    return (f' <filter name="{GCF_SEGMENT}">\n'
            + param("RichInt", "k", k)
            + flow_params(initial_metric, iterations, time_step, feature_weight)
            + enum("mode", gcf.MODES.index(mode), len(gcf.MODES))
            + param("RichInt", "landmarks", landmarks)
            + param("RichInt", "flowVertices", flow_vertices)
            + param("RichFloat", "sigma", sigma)
            + flag("splitConnected", split)
            + flag("segmentLayers", layers)
            + homogenise_params(homogenise, target)
            + " </filter>\n")


def distance_filter(vertex=0, initial_metric="heat", iterations=20, time_step=0.01, feature_weight=0.0,
                    colour=True):
    return (f' <filter name="{GCF_DISTANCE}">\n'
            + param("RichInt", "vertex", vertex)
            + flow_params(initial_metric, iterations, time_step, feature_weight)
            + flag("colourByQuality", colour) + " </filter>\n")


def select_vertices(condition):
    """MeshLab's own "Conditional Vertex Selection" (muparser; vi is the vertex index)."""
    return (' <filter name="Conditional Vertex Selection">\n' + param("RichString", "condSelect", condition)
            + " </filter>\n")


def f32(value):
    """A RichFloat reaches the C API as a float widened to double."""
    return float(np.float32(value))


def select_face_quality(segment):
    """MeshLab's own selection filter picks the segment to refine by its id in face quality."""
    return (' <filter name="Select by Face Quality">\n'
            + param("RichDynamicFloat", "minQ", segment, min=segment - 1, max=segment + 1)
            + param("RichDynamicFloat", "maxQ", segment, min=segment - 1, max=segment + 1)
            + flag("Inclusive", True) + " </filter>\n")


def select_all():
    return (' <filter name="Select All">\n' + flag("allFaces", True) + flag("allVerts", True)
            + " </filter>\n")


def script(*filters):
    return "<!DOCTYPE FilterScript>\n<FilterScript>\n" + "".join(filters) + "</FilterScript>\n"


# ---- running meshlabserver ----

def meshlab_input(mesh):
    """Debian's MeshLab 2020.09 aborts on reading any OBJ file (an assertion in vcglib's
    import_obj.h, with or without plugins), so OBJ meshes reach meshlabserver as binary PLY
    written by pymeshlab (the same vertices, unreferenced ones included, and faces)."""
    mesh = Path(mesh)
    if mesh.suffix.lower() != ".obj":
        return mesh
    converted = WORK / f"{mesh.stem}.from-obj.ply"
    if not converted.is_file():
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(mesh))
        ms.save_current_mesh(str(converted), binary=True, save_vertex_color=False,
                             save_face_color=False, save_vertex_quality=False, save_face_quality=False)
    return converted


def run_server(name, mesh, mlx, layers=(None,)):
    """Runs `mlx` on `mesh`; saves the current layer (None) or the given layer positions to
    WORK/name[.layer].ply with vertex/face quality and colour. Returns (process, outputs)."""
    mesh = meshlab_input(mesh)
    script_path = WORK / f"{name}.mlx"
    script_path.write_text(mlx)
    # run_plugin_tests.sh starts one X server (xvfb-run around this script) for all runs; on
    # its own, each run gets its own.
    cmd = ([] if os.environ.get("DISPLAY") else ["xvfb-run", "-a"]) + [SERVER, "-i", str(mesh)]
    outputs = []
    for layer in layers:
        out = WORK / (f"{name}.ply" if layer is None else f"{name}.layer{layer}.ply")
        out.unlink(missing_ok=True)
        cmd += ["-o", str(out)] + ([] if layer is None else ["-l", str(layer)])
        cmd += ["-m", "vq", "fq", "vc", "fc"]
        outputs.append(out)
    cmd += ["-s", str(script_path)]
    start = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    proc.elapsed = time.monotonic() - start
    (WORK / f"{name}.log").write_text(proc.stdout + proc.stderr)
    return proc, outputs


def load_ply(path):
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    m = ms.current_mesh()
    # meshlabserver leaves out of the file what the mesh does not have (the Fiedler vector
    # filter writes no face quality).
    return (m.vertex_matrix().astype(np.float32), m.face_matrix().astype(np.uint32),
            m.vertex_scalar_array() if m.has_vertex_scalar() else None,
            m.face_scalar_array() if m.has_face_scalar() else None)


def reference_mesh(vertices, faces):
    return gcfseg.Mesh(vertices, faces)


def quality_of(labels):
    """The plugin's quality for a label: the id, -1 for a vertex of no face."""
    return np.where(labels == gcfseg.NO_LABEL, -1.0, labels.astype(np.float64))


# ---- checks ----

ONLY = os.environ.get("GCFSEG_PLUGIN_ONLY")  # a regex: run only the checks whose name matches


def check(name):
    def wrap(fn):
        if ONLY and not re.search(ONLY, name):
            return fn
        try:
            detail = fn()
            results["passed"] += 1
            print(f"ok     {name}" + (f": {detail}" if detail else ""))
        except Exception as exc:  # a failed check must not stop the others
            results["failed"] += 1
            print(f"FAILED {name}: {exc}")
            traceback.print_exc(limit=3, file=sys.stdout)
        return fn
    return wrap


def expect_success(proc, outputs, stages=FIEDLER_STAGES):
    assert proc.returncode == 0, f"meshlabserver exited {proc.returncode}:\n{proc.stdout[-2000:]}"
    for out in outputs:
        assert out.is_file(), f"{out} not written"
    # meshlabserver's vcg::CallBackPos prints the stage text of each progress report: the core's
    # progress reached MeshLab's callback.
    missing = [stage for stage in stages if stage not in proc.stdout]
    assert not missing, f"no gcfseg progress stage {missing} in meshlabserver's output"


def assert_labels_equal(vq, fq, mesh):
    face = mesh.labels("face")
    vertex = mesh.labels("vertex")
    assert np.array_equal(fq, face.astype(np.float64)), \
        f"face quality differs from the C API's labels at {np.flatnonzero(fq != face)[:10]}"
    assert np.array_equal(vq, quality_of(vertex)), \
        f"vertex quality differs from the C API's labels at {np.flatnonzero(vq != quality_of(vertex))[:10]}"
    return f"{mesh.segment_count} segments, {len(fq)} faces equal"


def segmentation_case(name, mesh_path, k=3, window=0.05, weights="unit",
                      profile="absolute_then_average", split=False, thresholds=None):
    text = "" if thresholds is None else ", ".join(repr(float(t)) for t in thresholds)

    @check(f"{name}: {mesh_path.name} k={k} window={window} {weights} {profile} split={split} "
           f"thresholds=[{text}]")
    def _():
        proc, (out,) = run_server(name, mesh_path, script(fiedler_filter(
            SEGMENT, k, window, weights, profile, split, text)))
        expect_success(proc, [out], FIEDLER_STAGES + (("gcf-flow",) if weights == "gcf" else ()))
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        if weights == "gcf":
            gcf.compute_default_metric(ref)  # what the plugin does before GCF weights
        # RichFloat: the window reaches the C API as a float widened to double.
        ref.fiedler_segment(k, window=float(np.float32(window)), weights=weights, filter=profile,
                            split_connected=split, thresholds=thresholds)
        return assert_labels_equal(vq, fq, ref) + (f", meshlabserver {proc.elapsed:.1f} s" if weights == "gcf" else "")


def fiedler_automatic_k_case(mesh_path, weights="unit"):
    """k = 0 in the Fiedler filter: the labels equal the C API's, and the log gives each
    component's automatic k and ranked peak prominences as gcfseg_get_fiedler_peaks reports
    them (read here through the Python binding)."""
    @check(f"Fiedler automatic k: {mesh_path.name} {weights}")
    def _():
        proc, (out,) = run_server("fiedler-automatic-k", mesh_path,
                                  script(fiedler_filter(SEGMENT, 0, weights=weights)))
        expect_success(proc, [out], FIEDLER_STAGES)
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        ref.fiedler_segment(0, window=float(np.float32(0.05)), weights=weights)
        peaks = ref.fiedler_peaks(0)
        line = (f"gcfseg: Fiedler component 0: automatic k = {peaks.automatic_k}, "
                f"peak rule k = {peaks.peak_rule_k}; peak prominences / level")
        assert line in proc.stdout, f"the log lacks {line!r}"
        first = f"{peaks.prominences[0] / peaks.level:.3g}"
        assert first in proc.stdout.split(line, 1)[1].splitlines()[0], f"the log lacks the first prominence {first}"
        assert peaks.automatic_k == ref.segment_count
        return assert_labels_equal(vq, fq, ref) + f"; automatic k = {peaks.automatic_k}"


def defaults_of(fn):
    return {name: p.default for name, p in inspect.signature(fn).parameters.items()
            if p.default is not inspect.Parameter.empty}


def gcf_fields(options, filter_fn=None):
    """The options of a .mlx filter (`filter_fn`'s defaults for those not given: the script sets
    every parameter) as gcfseg_gcf_params fields, RichFloats as floats."""
    fields = {**defaults_of(filter_fn or gcf_filter), **options}
    for name in ("vertex", "colour"):
        fields.pop(name, None)
    if "split" in fields:
        fields["split_connected"] = fields.pop("split")
    for name in ("layers", "homogenise", "target"):
        fields.pop(name, None)
    for name in ("time_step", "sigma", "feature_weight"):
        if name in fields:
            fields[name] = f32(fields[name])
    return fields


def gcf_segmentation_case(name, mesh_path, **options):
    text = " ".join(f"{key}={value}" for key, value in options.items())

    @check(f"GCF segmentation {name}: {mesh_path.name} {text}")
    def _():
        proc, (out,) = run_server(name, mesh_path, script(gcf_filter(**options)))
        stages = GCF_STAGES if options.get("iterations", 100) else ("k-means",)
        expect_success(proc, [out], stages)
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        start = time.monotonic()
        gcf.gcf_segment(ref, **gcf_fields(options))
        reference_time = time.monotonic() - start
        return (assert_labels_equal(vq, fq, ref)
                + f"; meshlabserver {proc.elapsed:.1f} s, C API {reference_time:.1f} s")


def gcf_refine_case(mesh_path, segment, refine_k, weights, **options):
    @check(f"refine a GCF segmentation: {mesh_path.name} {options}, select segment {segment}, "
           f"refine k={refine_k} {weights}")
    def _():
        proc, (out,) = run_server("gcf-refine", mesh_path, script(
            gcf_filter(**options), select_face_quality(segment),
            fiedler_filter(REFINE, refine_k, weights=weights)))
        expect_success(proc, [out], GCF_STAGES)
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        gcf.gcf_segment(ref, **gcf_fields(options))
        before = ref.segment_count
        ref.refine(segment, refine_k, window=f32(0.05), weights=weights)
        assert ref.segment_count > before, "the reference refinement added no segment"
        return assert_labels_equal(vq, fq, ref)


def gcf_automatic_k_case(mesh_path, **options):
    """k = 0: the labels equal the C API's, and the log gives the evidence of each component's
    k as gcfseg_get_gcf_spectrum reports it (read here through the Python binding)."""
    @check(f"GCF automatic k: {mesh_path.name} {options}")
    def _():
        proc, (out,) = run_server("gcf-automatic-k", mesh_path, script(gcf_filter(k=0, **options)))
        expect_success(proc, [out], GCF_STAGES)
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        gcf.gcf_segment(ref, **gcf_fields(dict(k=0, **options)))
        sp = ref.gcf_spectrum(0)
        line = (f"GCF component 0 ({sp.n_vertices} vertices): k = {sp.k}, "
                f"automatic k = {sp.automatic_k}, eigengap k = {sp.eigengap_k}; eigenvalues of N: ")
        assert line in proc.stdout, f"the log lacks {line!r}"
        assert sp.automatic_k == ref.segment_count and sp.k >= sp.automatic_k
        return assert_labels_equal(vq, fq, ref) + f"; automatic k = {sp.automatic_k}"


def reuse_case(name, mesh_path, first, second, reference):
    """Two filters on the unchanged mesh in one script: the second reuses the first's handle and
    its GCF metric, so meshlabserver shows no flow step after the second filter starts; its
    labels must equal `reference(mesh)` on a fresh handle."""
    @check(f"metric reused: {name}: {mesh_path.name}")
    def _():
        proc, (out,) = run_server("reuse-" + name, mesh_path, script(first, second))
        expect_success(proc, [out], ("gcf-flow",))
        starts = [m.start() for m in re.finditer(r"filter: (GCF|Fiedler) Segmentation", proc.stdout)]
        assert len(starts) == 2, f"expected two filter starts in the output, found {len(starts)}"
        assert "gcf-flow" in proc.stdout[starts[0]:starts[1]], "the first filter ran no flow"
        assert "gcf-flow" not in proc.stdout[starts[1]:], "the second filter computed the metric again"
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        reference(ref)
        return assert_labels_equal(vq, fq, ref) + f", meshlabserver {proc.elapsed:.1f} s for both"


def distance_case(name, mesh_path, vertex=0, select=None, source=None, **flow):
    """GCF distance from `vertex`, or from the first vertex `select` (a MeshLab condition)
    selects, which must be `source`."""
    source = vertex if source is None else source

    @check(f"GCF distance {name}: {mesh_path.name} from vertex {source}"
           + (f" (selected by {select!r})" if select else "") + f" {flow}")
    def _():
        filters = ([select_vertices(select)] if select else []) + [distance_filter(vertex, **flow)]
        proc, (out,) = run_server("distance-" + name, mesh_path, script(*filters))
        expect_success(proc, [out], ("gcf-flow",) if flow.get("iterations", 20) else ())
        log = proc.stdout
        assert f"GCF distance from vertex {source} " in log, f"the log does not name source vertex {source}"
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        field = gcf.gcf_distance(ref, source, **gcf_fields(flow, distance_filter))
        # Vertices the field does not reach (other components, no face) get quality -1.
        expected = np.where(np.isfinite(field), field, -1.0).astype(np.float32).astype(np.float64)
        assert np.array_equal(vq, expected), \
            f"vertex quality differs from the C API's GCF distance at {np.flatnonzero(vq != expected)[:10]}"
        reached = np.isfinite(field)
        rng = f"[{field[reached].min():.4g}, {field[reached].max():.4g}]"
        return (f"{len(vq)} vertices equal ({int((~reached).sum())} unreached = -1), range {rng}, "
                f"meshlabserver {proc.elapsed:.1f} s")


def thresholds_for(mesh_path, quantiles):
    """Thresholds inside the mesh's own Fiedler range, as a user would read them off the
    "Fiedler Vector to Vertex Quality" colour map (computed here with the C API)."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(meshlab_input(mesh_path)))
    m = ms.current_mesh()
    ref = reference_mesh(m.vertex_matrix().astype(np.float32), m.face_matrix())
    ref.fiedler_segment(1)
    values = ref.fiedler_vector()
    return [float(np.quantile(values[np.isfinite(values)], q)) for q in quantiles]


def check_layers(proc, outs, v, f, ref):
    """Layer 1 + s must be the C API's gcfseg_get_segment_mesh of segment s (ref.segment_mesh):
    its vertex and face counts, its vertices (the positions of the segment's vertex ids, in
    order), its re-indexed triangles, quality = s; and the log names it "segment s" with those
    counts."""
    count = ref.segment_count
    assert len(outs) == 1 + count, f"{len(outs) - 1} layer files for {count} segments"
    sizes = []
    for segment, out in enumerate(outs[1:]):
        part = ref.segment_mesh(segment)
        lv, lf, lvq, lfq = load_ply(out)
        assert (len(lv), len(lf)) == (len(part.vertex_ids), len(part.face_ids)), \
            (f"layer {segment + 1}: {len(lv)} vertices and {len(lf)} faces, gcfseg_get_segment_mesh "
             f"gives {len(part.vertex_ids)} and {len(part.face_ids)}")
        assert np.array_equal(lv, v[part.vertex_ids]), f"layer {segment + 1}: vertices differ"
        assert np.array_equal(lf, part.faces.astype(np.uint32)), f"layer {segment + 1}: triangles differ"
        assert np.all(lfq == segment), f"layer {segment + 1} holds faces of other segments"
        line = (f'gcfseg: layer "segment {segment}": segment {segment}, {len(part.vertex_ids)} vertices, '
                f"{len(part.face_ids)} faces")
        assert line in proc.stdout, f"no log line {line!r}"
        sizes.append((len(part.vertex_ids), len(part.face_ids)))
    assert sum(n for _, n in sizes) == len(f), "the layers do not hold every face once"
    return f"{count} layers (vertices, faces) {sizes} as gcfseg_get_segment_mesh"


def layers_case(mesh_path, k):
    @check(f"segment layers: {mesh_path.name} k={k}: one layer per segment, the C API's segment meshes")
    def _():
        layers = [0] + list(range(1, k + 1))
        proc, outs = run_server("layers", mesh_path, script(fiedler_filter(SEGMENT, k, layers=True)),
                                layers=layers)
        expect_success(proc, outs)
        v, f, vq, fq = load_ply(outs[0])
        ref = reference_mesh(v, f)
        ref.fiedler_segment(k, window=float(np.float32(0.05)))
        assert_labels_equal(vq, fq, ref)
        return check_layers(proc, outs, v, f, ref)


def gcf_layers_case(mesh_path, k, **options):
    @check(f"GCF segment layers: {mesh_path.name} k={k} {options}: the C API's segment meshes")
    def _():
        proc, outs = run_server("gcf-layers", mesh_path, script(gcf_filter(k=k, layers=True, **options)),
                                layers=[0] + list(range(1, k + 1)))
        expect_success(proc, outs, GCF_STAGES)
        v, f, vq, fq = load_ply(outs[0])
        ref = reference_mesh(v, f)
        fields = gcf_fields(dict(k=k, **options))
        if options.get("homogenise"):
            ref.gcf_segment_homogenised(**fields, target_edge_length=f32(options.get("target", 0.0)))
        else:
            gcf.gcf_segment(ref, **fields)
        assert ref.segment_count == k, f"the reference made {ref.segment_count} segments, not {k}"
        assert_labels_equal(vq, fq, ref)
        return check_layers(proc, outs, v, f, ref)


def homogenised_case(name, mesh_path, method, target=0.0, **options):
    """The homogenise option: the labels must equal the binding's *_segment_homogenised on the
    same arrays (the remeshing and the transfer are the library's); the remesher's progress
    stages reach meshlabserver's output."""
    @check(f"homogenised {method} {name}: {mesh_path.name} target={target} {options}")
    def _():
        if method == "fiedler":
            mlx = script(fiedler_filter(SEGMENT, homogenise=True, target=target, **options))
            stages = ("remesh-", "transfer labels")
        else:
            mlx = script(gcf_filter(homogenise=True, target=target, **options))
            stages = ("remesh-", "gcf-flow", "transfer labels")
        # (meshlabserver prints a report only when its percentage changes: which of the
        # remesher's step names appear depends on the mesh.)
        proc, (out,) = run_server("homogenised-" + name, mesh_path, mlx)
        expect_success(proc, [out], stages)
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        if method == "fiedler":
            o = {**defaults_of(fiedler_filter), **options}
            ref.fiedler_segment_homogenised(o["k"], window=f32(o["window"]), weights=o["weights"],
                                            filter=o["profile"], split_connected=o["split"],
                                            target_edge_length=f32(target))
        else:
            ref.gcf_segment_homogenised(**gcf_fields(options), target_edge_length=f32(target))
        return assert_labels_equal(vq, fq, ref) + f", meshlabserver {proc.elapsed:.1f} s"


def refine_case(mesh_path, k, segment, refine_k, weights):
    @check(f"refine: {mesh_path.name} k={k}, select segment {segment} by face quality, refine k={refine_k} {weights}")
    def _():
        proc, (out,) = run_server("refine", mesh_path, script(
            fiedler_filter(SEGMENT, k), select_face_quality(segment),
            fiedler_filter(REFINE, refine_k, weights=weights)))
        expect_success(proc, [out])
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        ref.fiedler_segment(k, window=float(np.float32(0.05)))
        before = ref.segment_count
        ref.refine(segment, refine_k, window=float(np.float32(0.05)), weights=weights)
        assert ref.segment_count > before, "the reference refinement added no segment"
        return assert_labels_equal(vq, fq, ref)


def vector_case(mesh_path, weights):
    @check(f"Fiedler vector: {mesh_path.name} {weights} -> vertex quality")
    def _():
        proc, (out,) = run_server("vector", mesh_path, script(vector_filter(weights)))
        expect_success(proc, [out])
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        if weights == "gcf":
            gcf.compute_default_metric(ref)
        ref.fiedler_segment(1, weights=weights)
        expected = np.nan_to_num(ref.fiedler_vector(), nan=0.0).astype(np.float32).astype(np.float64)
        assert np.array_equal(vq, expected), \
            f"vertex quality differs from the C API's Fiedler vector at {np.flatnonzero(vq != expected)[:10]}"
        return f"{len(vq)} vertices equal, range [{vq.min():.4g}, {vq.max():.4g}]"


def error_case(name, mesh_path, mlx, expected):
    """meshlabserver stops a script whose filter failed with exit status 255 (its exit(-1));
    a signal (negative return code) or an abort would be a crash."""
    @check(f"error: {name}")
    def _():
        proc, (out,) = run_server("error-" + re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-"), mesh_path, mlx)
        log = proc.stdout + proc.stderr
        assert proc.returncode == 255, f"expected meshlabserver's failure exit 255, got {proc.returncode}:\n{log[-1500:]}"
        lines = [line for line in log.splitlines() if line.startswith("gcfseg: ") and expected in line]
        assert lines, f"no 'gcfseg: ...{expected}...' line in the log:\n{log[-1500:]}"
        assert f"Problem with filter" in log
        return lines[0]


def best_effort_case(name, mesh_path, mlx, reference, stages=FIEDLER_STAGES):
    """A k above what the mesh allows: the filter succeeds (exit 0) with the most the mesh allows,
    the labels equal the C API's for the same call (`reference(ref)` on the PLY's arrays), and
    meshlabserver's log shows each warning the library left, as "gcfseg: warning: <text>"."""
    @check(f"best effort: {name}")
    def _():
        proc, (out,) = run_server("best-effort-" + re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-"),
                                  mesh_path, mlx)
        expect_success(proc, [out], stages)
        v, f, vq, fq = load_ply(out)
        ref = reference_mesh(v, f)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gcfseg.GcfsegWarning)  # read from ref.warnings
            reference(ref)
        said = ref.warnings
        assert said and all("is more than the mesh allows" in w for w in said), \
            f"the reference call left no k warning: {said}"
        log = proc.stdout + proc.stderr
        for w in said:
            assert f"gcfseg: warning: {w}" in log, \
                f"no 'gcfseg: warning: {w}' line in the log:\n{log[-1500:]}"
        assert "Problem with filter" not in log
        return assert_labels_equal(vq, fq, ref) + f"; {said[-1]}"


def write_off(path, vertices, faces):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(vertices)} {len(faces)} 0\n")
        for v in vertices:
            out.write(" ".join(str(c) for c in v) + "\n")
        for f in faces:
            out.write("3 " + " ".join(str(i) for i in f) + "\n")


def box_with_loose_vertex():
    """A closed 2 x 1 x 1 box (rings of 4 vertices at x = 0, 1, 2) plus one vertex of no face:
    that vertex must get quality -1 (gcfseg's GCFSEG_NO_LABEL)."""
    v = [[x, int(j in (1, 2)), int(j >= 2)] for x in range(3) for j in range(4)] + [[5, 5, 5]]
    f = [[0, 2, 1], [0, 3, 2], [8, 9, 10], [8, 10, 11]]
    for x in range(2):
        for j in range(4):
            a, b = 4 * x + j, 4 * x + (j + 1) % 4
            f += [[a, b, b + 4], [a, b + 4, a + 4]]
    write_off(WORK / "box_loose_vertex.off", v, f)
    return WORK / "box_loose_vertex.off"


def bad_meshes():
    """A box with one NaN coordinate, and a point cloud (vertices, no face)."""
    box_v = [[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    box_f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
             [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    nan_v = [list(v) for v in box_v]
    nan_v[5][1] = "nan"
    write_off(WORK / "nan_box.off", nan_v, box_f)
    write_off(WORK / "points.off", box_v, [])
    return WORK / "nan_box.off", WORK / "points.off"


def main():
    WORK.mkdir(parents=True, exist_ok=True)
    camel, knight, bunny = DATA / "camelhead.off", DATA / "decimated-knight.off", DATA / "bunny.off"

    segmentation_case("camel-k4", camel, k=4)
    segmentation_case("knight-cot-split", knight, k=3, weights="cotangent", split=True)
    fiedler_automatic_k_case(knight)
    fiedler_automatic_k_case(camel, "cotangent")
    segmentation_case("cow-filter2", SAMPLES / "cow.obj", k=5, window=0.03, profile="average_then_absolute")
    segmentation_case("bone-cot", SAMPLES / "bone.ply", k=3, weights="cotangent")
    segmentation_case("bunny-thresholds", bunny, thresholds=thresholds_for(bunny, (0.25, 0.6, 0.9)))
    segmentation_case("hourglass-components", DATA / "hourglass_ico.obj", k=2)
    segmentation_case("fan3", DATA / "fan3.obj", k=1)
    segmentation_case("box-loose-vertex", box_with_loose_vertex(), k=2)
    if (SHARED / "armadillo.obj").is_file():
        segmentation_case("armadillo-k6", SHARED / "armadillo.obj", k=6)
    else:
        print(f"note: {SHARED / 'armadillo.obj'} not found, the 43k-vertex case is skipped")
    layers_case(camel, 3)
    homogenised_case("knight-default-length", knight, "fiedler", k=3)
    homogenised_case("camel-cotangent", camel, "fiedler", target=0.02, k=4, weights="cotangent")
    refine_case(knight, 3, 1, 2, "unit")
    refine_case(camel, 2, 0, 3, "cotangent")
    vector_case(camel, "unit")
    vector_case(DATA / "fan3.obj", "cotangent")

    # GCF. The exact metric is n flows of `iterations` steps (about a minute for 1500 vertices
    # at 100 steps on 2 cores): the knight (502 vertices) with few steps, or landmarks.
    hourglass = DATA / "hourglass_ico.obj"
    gcf_segmentation_case("knight-landmark", knight, k=4, mode="landmark", landmarks=32, iterations=30)
    gcf_segmentation_case("knight-exact-split", knight, k=3, mode="exact", iterations=10, time_step=0.02,
                          split=True)
    gcf_segmentation_case("knight-euclidean-features", knight, k=5, initial_metric="euclidean",
                          mode="landmark", landmarks=48, iterations=20, sigma=0.1, feature_weight=1.0)
    gcf_segmentation_case("knight-dijkstra-no-flow", knight, k=3, initial_metric="dijkstra", mode="exact",
                          iterations=0)
    gcf_segmentation_case("hourglass", hourglass, k=2, mode="auto", iterations=10)
    # The landmark flows on a proxy of the 502-vertex knight (asked for 200, the remesh keeps
    # creases and has 490), and on the knight itself (-1, the C API's UINT32_MAX).
    gcf_segmentation_case("knight-proxy", knight, k=4, mode="landmark", landmarks=24, flow_vertices=200,
                          iterations=20)
    gcf_segmentation_case("knight-full-resolution", knight, k=4, mode="landmark", landmarks=24,
                          flow_vertices=-1, iterations=20)
    gcf_refine_case(knight, 0, 2, "cotangent", k=3, mode="landmark", iterations=20)
    gcf_automatic_k_case(knight, mode="landmark", landmarks=32, iterations=20)
    exact10 = dict(mode="exact", iterations=10)
    reuse_case("GCF segmentation, then another k and sigma", knight, gcf_filter(k=3, **exact10),
               gcf_filter(k=5, sigma=0.05, **exact10),
               lambda ref: gcf.gcf_segment(ref, **gcf_fields(dict(k=5, sigma=0.05, **exact10))))
    # GCF weights in the Fiedler filter: the default metric (exact on 502 vertices, 100 steps),
    # then another k with GCF weights, which keeps that metric.
    reuse_case("Fiedler with GCF weights, then another k", knight, fiedler_filter(SEGMENT, 3, weights="gcf"),
               fiedler_filter(SEGMENT, 4, weights="gcf"),
               lambda ref: (gcf.compute_default_metric(ref), ref.fiedler_segment(4, window=f32(0.05), weights="gcf")))
    vector_case(knight, "gcf")
    gcf_layers_case(knight, 3, mode="landmark", landmarks=16, iterations=10)
    homogenised_case("knight-gcf-landmark", knight, "gcf", target=0.0, k=3, mode="landmark",
                     landmarks=16, iterations=10)
    gcf_layers_case(hourglass, 2, mode="landmark", landmarks=16, iterations=10, homogenise=True)
    distance_case("index", knight, vertex=17, iterations=50)
    distance_case("selection", knight, vertex=0, select="(vi == 137) || (vi == 400)", source=137,
                  initial_metric="dijkstra", iterations=20, time_step=0.02)
    distance_case("initial-loose-vertex", box_with_loose_vertex(), vertex=0, iterations=0)
    distance_case("hourglass", hourglass, vertex=0, iterations=10)

    nan_box, points = bad_meshes()
    segment = script(fiedler_filter(SEGMENT))
    error_case("NaN coordinate", nan_box, segment, "non-finite coordinate")
    error_case("NaN coordinate (Fiedler vector)", nan_box, script(vector_filter()), "non-finite coordinate")
    error_case("point cloud without faces", points, segment, "the mesh was rejected")
    error_case("refine before any segmentation", knight, script(select_all(), fiedler_filter(REFINE, 2)),
               "has no gcfseg segmentation to refine")
    error_case("refine with no face selected", knight,
               script(fiedler_filter(SEGMENT), fiedler_filter(REFINE, 2)), "no face is selected")
    # k too large: best effort, the most the mesh allows and a warning in the log.
    best_effort_case("Fiedler k too large", knight, script(fiedler_filter(SEGMENT, k=100000)),
                     lambda ref: ref.fiedler_segment(100000, window=f32(0.05)))
    best_effort_case("refine k too large", knight,
                     script(fiedler_filter(SEGMENT, 3), select_face_quality(1),
                            fiedler_filter(REFINE, 100000)),
                     lambda ref: (ref.fiedler_segment(3, window=f32(0.05)),
                                  ref.refine(1, 100000, window=f32(0.05))))
    best_effort_case("GCF k too large", knight, script(gcf_filter(k=600, mode="landmark", iterations=2)),
                     lambda ref: gcf.gcf_segment(ref, **gcf_fields(dict(k=600, mode="landmark",
                                                                        iterations=2))),
                     stages=GCF_STAGES)
    best_effort_case("homogenised Fiedler k too large", knight,
                     script(fiedler_filter(SEGMENT, k=100000, homogenise=True)),
                     lambda ref: ref.fiedler_segment_homogenised(100000, window=f32(0.05)),
                     stages=())
    error_case("k negative", knight, script(fiedler_filter(SEGMENT, k=-1)), "k must be at least 0")
    error_case("threshold not a number", knight, script(fiedler_filter(SEGMENT, thresholds="0.1, abc")),
               'threshold "abc" is not a number')
    error_case("thresholds not increasing", knight, script(fiedler_filter(SEGMENT, thresholds="0.02 -0.01")),
               "invalid argument")

    gcf_fast = dict(mode="landmark", iterations=2)
    error_case("GCF k negative", knight, script(gcf_filter(k=-1, **gcf_fast)), "k must be at least 0")
    error_case("GCF time step negative", knight, script(gcf_filter(time_step=-0.01, **gcf_fast)),
               "time_step is")
    error_case("GCF sigma negative", knight, script(gcf_filter(sigma=-1.0, **gcf_fast)), "sigma must be")
    error_case("GCF flow vertices below 200", knight, script(gcf_filter(flow_vertices=100, **gcf_fast)),
               "flow_vertices is 100")
    error_case("GCF flow vertices negative", knight, script(gcf_filter(flow_vertices=-2, **gcf_fast)),
               "flowVertices must be at least 0")
    error_case("GCF NaN coordinate", nan_box, script(gcf_filter(**gcf_fast)), "non-finite coordinate")
    error_case("refine with GCF weights", knight,
               script(gcf_filter(k=2, **gcf_fast), select_face_quality(0), fiedler_filter(REFINE, 2, weights="gcf")),
               "use unit or cotangent weights")
    error_case("GCF distance vertex out of range", knight, script(distance_filter(vertex=502)),
               "vertex index 502 is out of range")
    error_case("GCF distance iterations negative", knight, script(distance_filter(iterations=-1)),
               "iterations must be at least 0")
    error_case("GCF distance from a loose vertex", box_with_loose_vertex(), script(distance_filter(vertex=12)),
               "referenced by no triangle")

    error_case("homogenise with GCF weights", knight,
               script(fiedler_filter(SEGMENT, weights="gcf", homogenise=True)), "use unit or cotangent weights")
    error_case("homogenise target length negative", knight,
               script(fiedler_filter(SEGMENT, homogenise=True, target=-1.0)), "target_edge_length = -1")
    error_case("GCF homogenise target length negative", knight,
               script(gcf_filter(homogenise=True, target=-1.0, **gcf_fast)), "target_edge_length = -1")

    print(f"{results['passed']} passed, {results['failed']} failed")
    return 1 if results["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
