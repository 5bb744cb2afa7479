"""Segments a list of meshes on a Dask cluster: one task per mesh, each on a worker process
that reads the file, segments it with the binding and sends the labels back; a mesh that
fails is reported and the others still finish. From the repository root, with the binding
and dask[distributed] installed (pip install ./bindings/python "dask[distributed]"):

    # a cluster of local worker processes, made and closed by the script:
    python examples/python/segment_dask.py tests/data/*.off --out build/dask
    # a running cluster (dask scheduler; dask worker tcp://host:8786 on each machine):
    python examples/python/segment_dask.py --scheduler tcp://host:8786 meshes/*.ply --out labels

Each worker needs the binding (pip install ./bindings/python bundles libgcfseg.so; or set
GCFSEG_LIBRARY in the workers' environment) and must see the mesh files under the same paths
(a shared file system); the labels come back to this process, which writes them. The labels
are those of a single-process run: the library's results depend on neither the machine's
cores nor the thread count (--threads, per task). --verify segments every mesh again here
and exits non-zero when any label differs.

Writes OUT/<mesh name>.labels (one face label per line) and prints a line per mesh; exits 1
when a mesh failed.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

import gcfseg


def segment_file(path: str, method: str, k: int, threads: int) -> dict:
    """Runs on a worker: one mesh's labels, or its error (never raises, so that one bad mesh
    does not take the batch's results with it)."""
    start = time.perf_counter()
    try:
        with gcfseg.load(path) as mesh:
            if method == "gcf":
                labels = mesh.gcf_segment(k, threads=threads)
            else:
                labels = mesh.fiedler_segment(k)
            return {"path": path, "labels": labels, "vertices": mesh.n_vertices,
                    "segments": mesh.segment_count, "warnings": mesh.warnings,
                    "seconds": time.perf_counter() - start, "error": None}
    except (gcfseg.GcfsegError, OSError, ValueError) as e:
        return {"path": path, "labels": None, "error": f"{type(e).__name__}: {e}",
                "seconds": time.perf_counter() - start}


def segment_on_cluster(client, paths, method: str = "fiedler", k: int = 3, threads: int = 1):
    """One task per mesh on `client`'s cluster; the results in the order of `paths`."""
    futures = client.map(segment_file, paths, method=method, k=k, threads=threads,
                         pure=False)
    return client.gather(futures)


def segment_here(paths, method: str = "fiedler", k: int = 3, threads: int = 1):
    """The same in this process, one mesh after the other (what --verify compares with)."""
    return [segment_file(p, method, k, threads) for p in paths]


def same_labels(a: dict, b: dict) -> bool:
    if a["error"] or b["error"]:
        return a["error"] == b["error"]
    return np.array_equal(a["labels"], b["labels"])


def local_client(workers: int):
    """A cluster of `workers` worker processes on this machine, one thread each."""
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("meshes", nargs="+", help="mesh files (.off, .obj, .ply, .stl)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler "
                        "(default: a local cluster made for this run)")
    parser.add_argument("--workers", type=int, default=2,
                        help="worker processes of the local cluster (default 2)")
    parser.add_argument("--method", choices=("fiedler", "gcf"), default="fiedler")
    parser.add_argument("-k", type=int, default=3, help="segments per component (0: automatic)")
    parser.add_argument("--threads", type=int, default=1,
                        help="threads per task for the GCF metric (default 1)")
    parser.add_argument("--out", default="dask_labels", help="folder for the labels")
    parser.add_argument("--verify", action="store_true",
                        help="segment every mesh again in this process and compare the labels")
    args = parser.parse_args(argv)

    from dask.distributed import Client
    client = Client(args.scheduler) if args.scheduler else local_client(args.workers)
    try:
        start = time.perf_counter()
        results = segment_on_cluster(client, args.meshes, args.method, args.k, args.threads)
        elapsed = time.perf_counter() - start
        workers = len(client.scheduler_info()["workers"])
    finally:
        client.close()

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    failed = 0
    for r in results:
        name = Path(r["path"]).stem
        if r["error"]:
            failed += 1
            print(f"{r['path']}: FAILED: {r['error']}", file=sys.stderr)
            continue
        np.savetxt(out / f"{name}.labels", r["labels"], fmt="%d")
        for w in r["warnings"]:
            print(f"{r['path']}: warning: {w}", file=sys.stderr)
        print(f"{r['path']}: {r['vertices']} vertices, {r['segments']} segments, "
              f"{r['seconds']:.2f} s")
    print(f"{len(results)} meshes on {workers} workers in {elapsed:.2f} s: "
          f"{len(results) - failed} segmented, {failed} failed; labels in {out}")

    if args.verify:
        here = segment_here(args.meshes, args.method, args.k, args.threads)
        differ = [a["path"] for a, b in zip(results, here) if not same_labels(a, b)]
        if differ:
            print(f"labels differ from a single-process run: {differ}", file=sys.stderr)
            return 1
        print("verified: the same labels as a single-process run")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
