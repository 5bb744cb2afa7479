#!/usr/bin/env python3
"""Side by side with CGAL (a benchmark, not a test): CGAL's shape-diameter-function
segmentation (bench/cgal/sdf_segment.cpp: CGAL::sdf_values + CGAL::segmentation_from_sdf_values,
their documented defaults, k = the humans' most common count, one thread) beside gcfseg's
default GCF segmentation and its Fiedler segmentation, both with automatic k
(`gcfseg segment MESH --method gcf|fiedler -k 0`), on the same meshes of the Princeton
Segmentation Benchmark's development set, one after the other in this one script.

    python3 bench/cgal_side_by_side.py [DIR] [--sample N] [--repeats R] [--ids 4,5,6]
        [--cgal-k human|N] [--out DIR] [--per-mesh] [--bin PATH] [--threads T]

DIR (default ~/.cache/gcfseg/psb-dev) holds off/ID.off, seg/ID/ID_N.seg (one face label per
line, one file per human), ids.txt and categories.tsv (id, category). `--sample N` (default 5)
takes the first N ids of each category in ids.txt's order; `--ids` lists the ids instead.
Each method runs R times per mesh (default 1), the times are the medians over the repeats.

Per mesh and as medians over the meshes it prints: the algorithm seconds of each (CGAL: its
sdf + graph-cut time, reading excluded; gcfseg: summary.json's stages without reading the file
and writing the outputs, i.e. without the picture, the profile plot and the PLY), the process
wall seconds of each, the ratios gcfseg / CGAL, the segment count, and the Rand Index error of
each against the mesh's humans (`gcfseg quality`, averaged over the mesh's .seg files); then
the fraction of meshes on which gcfseg's GCF is faster than CGAL. The table (markdown) and
the JSON go to --out DIR (default bench/out/cgal_side_by_side) as cgal_side_by_side.md and
.json, aggregates only unless --per-mesh: the data set is for academic use, and nothing
derived per mesh from it belongs in the repository.

The CGAL program is compiled once into build/sdf_segment (g++ -O2 -DNDEBUG; CGAL is header
only, plus gmp and mpfr); when Debian's libcgal-dev is missing, it is installed with apt-get
(as root). The gcfseg binary is --bin, or $CARGO_TARGET_DIR/release/gcfseg (target/ by default),
built with cargo when missing. --threads T goes to gcfseg's GCF runs (default: gcfseg's own
default, all cores); CGAL's segmentation has no parallel code and runs on one thread.
Only the Python standard library is used.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCE = ROOT / "bench" / "cgal" / "sdf_segment.cpp"
CGAL_BIN = ROOT / "build" / "sdf_segment"
CGAL_HEADER = Path("/usr/include/CGAL/mesh_segmentation.h")
# summary.json's timings that are not the segmentation: reading the file, writing the outputs.
NOT_ALGORITHM = {"read", "write_ply", "write_labels", "export_segments", "render", "plot", "total"}
METHODS = ("cgal", "gcf", "fiedler")
NAMES = {"cgal": "CGAL SDF", "gcf": "gcfseg GCF", "fiedler": "gcfseg Fiedler"}


def die(msg):
    print(f"cgal_side_by_side: {msg}", file=sys.stderr)
    sys.exit(2)


def build_cgal():
    if not CGAL_HEADER.exists():
        if os.geteuid() != 0:
            die("CGAL is missing: install Debian's libcgal-dev (apt-get install -y libcgal-dev)")
        print("installing libcgal-dev with apt-get", file=sys.stderr)
        subprocess.run(["apt-get", "install", "-y", "libcgal-dev"], check=True,
                       stdout=subprocess.DEVNULL)
    if CGAL_BIN.exists() and CGAL_BIN.stat().st_mtime >= SOURCE.stat().st_mtime:
        return
    CGAL_BIN.parent.mkdir(exist_ok=True)
    print(f"compiling {CGAL_BIN.relative_to(ROOT)}", file=sys.stderr)
    subprocess.run(["g++", "-O2", "-DNDEBUG", "-std=c++17", "-o", str(CGAL_BIN), str(SOURCE),
                    "-lgmp", "-lmpfr"], check=True)


def gcfseg_binary(path):
    if path:
        return Path(path)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    binary = target / "release" / "gcfseg"
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "gcfseg-cli"], cwd=ROOT, check=True)
    return binary


def choose(data, sample, ids_arg):
    categories = {}
    for line in (data / "categories.tsv").read_text().splitlines():
        f = line.split("\t")
        if len(f) >= 2:
            categories[f[0].strip()] = f[1].strip()
    ids = (data / "ids.txt").read_text().split()
    if ids_arg:
        wanted = ids_arg.split(",")
        return [(i, categories.get(i, "unknown")) for i in wanted]
    taken = Counter()
    chosen = []
    for i in ids:
        c = categories.get(i, "unknown")
        if taken[c] < sample:
            taken[c] += 1
            chosen.append((i, c))
    return chosen


def humans(data, mesh_id):
    folder = data / "seg" / mesh_id
    return sorted(folder.glob(f"{mesh_id}_*.seg"))


def segment_count(path):
    return len(set(path.read_text().split()))


def human_k(segs):
    """The most common count of distinct labels over the humans, ties to the smaller."""
    counts = Counter(segment_count(s) for s in segs)
    best = max(counts.values())
    return min(k for k, n in counts.items() if n == best)


def run_cgal(mesh, k, labels):
    start = time.perf_counter()
    p = subprocess.run([str(CGAL_BIN), str(mesh), str(k), str(labels)], capture_output=True,
                       text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        return {"error": (p.stderr.strip() or f"exit status {p.returncode}")[-300:]}
    fields = dict(w.split("=", 1) for w in p.stdout.split() if "=" in w)
    sdf, cut = float(fields["sdf_s"]), float(fields["graphcut_s"])
    return {"algorithm": sdf + cut, "sdf": sdf, "graphcut": cut, "wall": wall,
            "segments": int(fields["segments"]), "labels": labels,
            "faces": int(fields["faces"]), "vertices": int(fields["vertices"])}


def run_gcfseg(binary, mesh, method, out, threads):
    cmd = [str(binary), "segment", str(mesh), "--method", method, "-k", "0", "-o", str(out),
           "--quiet"]
    if method == "gcf" and threads is not None:
        cmd += ["--threads", str(threads)]
    start = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        return {"error": (p.stderr.strip() or f"exit status {p.returncode}")[-300:]}
    summary = json.loads((out / "summary.json").read_text())
    t = summary["timings_seconds"]
    algorithm = sum(v for n, v in t.items() if n not in NOT_ALGORITHM)
    r = {"algorithm": algorithm, "wall": wall, "segments": summary["segments"]["count"],
         "labels": out / "labels.seg", "stages": {n: v for n, v in t.items() if n != "total"}}
    if method == "gcf" and algorithm > 0:
        r["flow_share"] = t.get("gcf-flow", 0.0) / algorithm
    return r


def ri_error(binary, mesh, labels, segs):
    errors = []
    for s in segs:
        p = subprocess.run([str(binary), "quality", "--json", str(mesh), str(labels),
                            "--ground-truth", str(s)], capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(p.stderr.strip()[-300:])
        errors.append(json.loads(p.stdout)["rand_index_error"])
    return sum(errors) / len(errors)


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def fmt(x, digits=2, suffix=""):
    if x is None:
        return "—"
    return f"{x:.{digits}f}{suffix}"


def measure(args, binary, data, mesh_id, category, tmp):
    mesh = data / "off" / f"{mesh_id}.off"
    segs = humans(data, mesh_id)
    row = {"id": mesh_id, "category": category, "humans": len(segs)}
    if not mesh.exists() or not segs:
        row["error"] = "mesh or human segmentations missing"
        return row
    row["human_k"] = human_k(segs)
    k = row["human_k"] if args.cgal_k == "human" else int(args.cgal_k)
    row["cgal_k"] = k
    runs = {m: [] for m in METHODS}
    for r in range(args.repeats):
        runs["cgal"].append(run_cgal(mesh, k, tmp / f"cgal{r}.seg"))
        runs["gcf"].append(run_gcfseg(binary, mesh, "gcf", tmp / f"gcf{r}", args.threads))
        runs["fiedler"].append(run_gcfseg(binary, mesh, "fiedler", tmp / f"fiedler{r}", None))
    for x in runs["cgal"]:
        if "faces" in x:
            row["faces"], row["vertices"] = x["faces"], x["vertices"]
    for m in METHODS:
        ok = [x for x in runs[m] if "error" not in x]
        if not ok:
            row[m] = {"error": runs[m][0]["error"]}
            continue
        res = {
            "algorithm": median(x["algorithm"] for x in ok),
            "wall": median(x["wall"] for x in ok),
            "segments": ok[0]["segments"],
            "failed_repeats": len(runs[m]) - len(ok),
        }
        if m == "cgal":
            res["sdf"] = median(x["sdf"] for x in ok)
            res["graphcut"] = median(x["graphcut"] for x in ok)
        if m == "gcf":
            res["flow_share"] = median(x.get("flow_share") for x in ok)
        try:
            res["ri_error"] = ri_error(binary, mesh, ok[0]["labels"], segs)
        except RuntimeError as e:
            res["ri_error"] = None
            res["quality_error"] = str(e)
        row[m] = res
    for m in ("gcf", "fiedler"):
        c, g = row.get("cgal", {}), row.get(m, {})
        if "algorithm" in c and "algorithm" in g and c["algorithm"] > 0:
            g["ratio"] = g["algorithm"] / c["algorithm"]
            g["wall_ratio"] = g["wall"] / c["wall"]
    return row


def mesh_line(row):
    if "error" in row:
        return f"{row['id']:>4} {row['category']:<10} error: {row['error']}"
    parts = [f"{row['id']:>4} {row['category']:<10} {row.get('vertices', '?'):>6} v k={row['cgal_k']:<2}"]
    for m in METHODS:
        r = row[m]
        if "error" in r:
            parts.append(f"| {m}: FAILED ({r['error'].splitlines()[-1][:80]})")
            continue
        s = f"| {m} {r['algorithm']:6.2f} s (wall {r['wall']:6.2f}) {r['segments']:>3} seg RI {fmt(r['ri_error'], 3)}"
        if "ratio" in r:
            s += f" {r['ratio']:6.2f}x"
        parts.append(s)
    return " ".join(parts)


def aggregate(rows):
    agg = {}
    for m in METHODS:
        ok = [r[m] for r in rows if m in r and "algorithm" in r[m]]
        a = {
            "meshes": len(ok),
            "failed": sum(1 for r in rows if m in r and "error" in r[m]),
            "algorithm": median(x["algorithm"] for x in ok),
            "wall": median(x["wall"] for x in ok),
            "segments": median(x["segments"] for x in ok),
            "one_segment": sum(1 for x in ok if x["segments"] == 1),
            "ri_error_median": median(x.get("ri_error") for x in ok),
            "ri_error_mean": mean(x.get("ri_error") for x in ok),
        }
        if m != "cgal":
            a["ratio"] = median(x.get("ratio") for x in ok)
            a["wall_ratio"] = median(x.get("wall_ratio") for x in ok)
            both = [x for x in ok if "ratio" in x]
            a["compared"] = len(both)
            a["faster"] = sum(1 for x in both if x["ratio"] < 1.0)
            a["faster_wall"] = sum(1 for x in both if x["wall_ratio"] < 1.0)
            pairs = [(r[m]["ri_error"], r["cgal"]["ri_error"]) for r in rows
                     if "ratio" in r.get(m, {}) and r[m].get("ri_error") is not None
                     and r["cgal"].get("ri_error") is not None]
            a["better_ri"] = sum(1 for g, c in pairs if g < c)
        if m == "cgal":
            a["sdf"] = median(x["sdf"] for x in ok)
            a["graphcut"] = median(x["graphcut"] for x in ok)
        if m == "gcf":
            a["flow_share"] = median(x.get("flow_share") for x in ok)
        agg[m] = a
    return agg


def markdown(agg, rows, args, per_mesh):
    lines = [
        "| method | k | algorithm s | process wall s | gcfseg / CGAL (algorithm) | gcfseg / CGAL (wall) | faster than CGAL | segments | RI error (median) | RI error (mean) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m in METHODS:
        a = agg[m]
        k = "automatic"
        if m == "cgal":
            k = "humans' most common" if args.cgal_k == "human" else args.cgal_k
        ratio = fmt(a.get("ratio"), 2, "×") if m != "cgal" else "—"
        wratio = fmt(a.get("wall_ratio"), 2, "×") if m != "cgal" else "—"
        faster = f"{a['faster']} / {a['compared']}" if m != "cgal" else "—"
        lines.append(
            f"| {NAMES[m]} | {k} | {fmt(a['algorithm'])} | {fmt(a['wall'])} | {ratio} | {wratio} "
            f"| {faster} | {fmt(a['segments'], 0)} | {fmt(a['ri_error_median'], 3)} "
            f"| {fmt(a['ri_error_mean'], 3)} |")
    c, g = agg["cgal"], agg["gcf"]
    notes = [
        "",
        f"Medians over {len(rows)} meshes ({args.repeats} run(s) each, the median per mesh); "
        f"CGAL's algorithm time is SDF {fmt(c.get('sdf'))} s + graph cut {fmt(c.get('graphcut'))} s "
        f"(medians); GCF's flow stage takes a median {fmt((g.get('flow_share') or 0) * 100, 0)} % "
        f"of its algorithm time. GCF's RI error is below CGAL's on {g.get('better_ri', 0)} of "
        f"{g.get('compared', 0)} meshes; GCF is faster than CGAL on "
        f"{g.get('faster', 0)} / {g.get('compared', 0)} meshes (algorithm time), "
        f"{g.get('faster_wall', 0)} / {g.get('compared', 0)} (process wall time). "
        f"Single-segment results: CGAL {c['one_segment']}, GCF {g['one_segment']}, "
        f"Fiedler {agg['fiedler']['one_segment']}.",
    ]
    failures = [(r["id"], m, r[m]["error"]) for r in rows for m in METHODS
                if m in r and "error" in r[m]]
    failures += [(r["id"], "-", r["error"]) for r in rows if "error" in r]
    if failures:
        notes.append("")
        notes.append(f"Failures: {len(failures)} ({', '.join(f'{m} on {i}' for i, m, _ in failures)}).")
    lines += notes
    if per_mesh:
        lines += ["", "| id | category | k | CGAL s | GCF s | Fiedler s | GCF/CGAL | CGAL RI | GCF RI | Fiedler RI |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if "error" in r:
                continue
            def cell(m, key, d=2):
                return fmt(r[m].get(key), d) if m in r else "—"
            lines.append(f"| {r['id']} | {r['category']} | {r['cgal_k']} | {cell('cgal', 'algorithm')} "
                         f"| {cell('gcf', 'algorithm')} | {cell('fiedler', 'algorithm')} "
                         f"| {fmt(r['gcf'].get('ratio'), 2)} | {cell('cgal', 'ri_error', 3)} "
                         f"| {cell('gcf', 'ri_error', 3)} | {cell('fiedler', 'ri_error', 3)} |")
    return "\n".join(lines) + "\n"


def plain(row):
    """A per-mesh row without paths, for the JSON."""
    out = {}
    for key, v in row.items():
        if isinstance(v, dict):
            out[key] = {a: b for a, b in v.items() if a not in ("labels",)}
        else:
            out[key] = v
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", nargs="?", default=str(Path.home() / ".cache/gcfseg/psb-dev"))
    p.add_argument("--sample", type=int, default=5, help="first N ids per category (default 5)")
    p.add_argument("--ids", help="comma-separated ids instead of --sample")
    p.add_argument("--repeats", type=int, default=1, help="runs per method and mesh (default 1)")
    p.add_argument("--out", default=str(ROOT / "bench" / "out" / "cgal_side_by_side"))
    p.add_argument("--per-mesh", action="store_true",
                   help="per-mesh rows in the written files too (local use only)")
    p.add_argument("--bin", help="the gcfseg binary (default $CARGO_TARGET_DIR/release/gcfseg)")
    p.add_argument("--threads", type=int, help="gcfseg GCF's --threads (default: its own)")
    p.add_argument("--cgal-k", default="human",
                   help="CGAL's number of clusters: 'human' (the humans' most common count, "
                        "the default) or a fixed number (CGAL's own default is 5)")
    args = p.parse_args()
    if args.sample < 1 or args.repeats < 1:
        die("--sample and --repeats must be positive")
    if args.cgal_k != "human" and not (args.cgal_k.isdigit() and int(args.cgal_k) > 0):
        die("--cgal-k takes 'human' or a positive number")
    data = Path(args.dir).expanduser()
    if not (data / "ids.txt").exists():
        die(f"{data}/ids.txt not found (the PSB dev set's layout: off/ID.off, seg/ID/ID_N.seg, "
            "ids.txt, categories.tsv)")
    build_cgal()
    binary = gcfseg_binary(args.bin)
    chosen = choose(data, args.sample, args.ids)
    print(f"{len(chosen)} meshes, {args.repeats} repeat(s); gcfseg {binary}", file=sys.stderr)
    rows = []
    started = time.perf_counter()
    for mesh_id, category in chosen:
        tmp = Path(tempfile.mkdtemp(prefix="cgal_sbs_"))
        try:
            row = measure(args, binary, data, mesh_id, category, tmp)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        rows.append(row)
        print(mesh_line(row), flush=True)
    agg = aggregate(rows)
    table = markdown(agg, rows, args, per_mesh=False)
    print()
    print(table, end="")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "cgal_side_by_side.md").write_text(markdown(agg, rows, args, args.per_mesh))
    doc = {
        "meshes": len(rows),
        "sample_per_category": None if args.ids else args.sample,
        "repeats": args.repeats,
        "seconds": time.perf_counter() - started,
        "gcfseg_threads": args.threads,
        "cgal_k": args.cgal_k,
        "medians": agg,
    }
    if args.per_mesh:
        doc["per_mesh"] = [plain(r) for r in rows]
    (out / "cgal_side_by_side.json").write_text(json.dumps(doc, indent=2, default=str) + "\n")
    print(f"\nwrote {out}/cgal_side_by_side.md and .json", file=sys.stderr)


if __name__ == "__main__":
    main()
