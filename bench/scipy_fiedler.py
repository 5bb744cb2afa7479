#!/usr/bin/env python3
"""The scipy/ARPACK half of bench/run_fiedler_bench.sh (a benchmark, not a test).

    python bench/scipy_fiedler.py [--repeat N] [--out DIR] [--sigma S] [--threads T]
    python bench/scipy_fiedler.py --table [--out DIR]

Benchmark mode reads OUT/rust_results.json, written by
`cargo run --release --example bench_fiedler`, and for each size loads the exact problem
gcfseg solved (OUT/edges_KEY.npy: the unit-weight edge list, u32 pairs, of the connected
component), builds L = D - W with scipy.sparse (CSC), and times, N times each,

    scipy.sparse.linalg.eigsh(L, k=4, sigma=SIGMA, which='LM', v0=fixed)

i.e. ARPACK in shift-invert mode, the usual scipy recipe for the smallest eigenpairs. The
time includes eigsh's own sparse LU factorisation of L - SIGMA*I (SuperLU), as gcfseg's
includes its Cholesky. L is singular (the constants are its kernel), so SIGMA must not be 0:
the default SIGMA = -1e-5 is a small negative shift, about 1e-6 of the diagonal scale
(mean degree ~6) and well below lambda2 of these meshes (>= 1e-4), which makes L - SIGMA*I
positive definite. k = 4 covers the zero eigenvalue plus lambda2..lambda4, the three pairs
gcfseg computes. ARPACK's default tolerance (machine precision) and ncv are kept; v0 is a
fixed pseudo-random vector so that repetitions do the same work. BLAS threads are limited
to --threads (2) with threadpoolctl. Results go to OUT/scipy_results.json.

Table mode joins both result files and prints the comparison and the project's goals
(PASS/FAIL, informational: the exit code is 0 either way).
"""

import argparse
import gc
import json
import math
import os
import platform
import statistics
import sys
import time

GOAL_RATIO = 2.0  # scipy median / gcfseg median, at every size
GOAL_100K_SECONDS = 0.5  # gcfseg Fiedler solve median at ~100k vertices
GOAL_PEAK_MB = 500.0  # gcfseg child process peak RSS, at every size
LAMBDA_AGREEMENT = 1e-8  # relative difference above which the two solutions disagree


def proc_status_kb(field):
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def reset_hwm():
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def busy_cpu_seconds():
    """CPU time of the whole machine outside idle and iowait (/proc/stat), in seconds."""
    try:
        with open("/proc/stat") as f:
            fields = [float(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    return (sum(fields) - fields[3] - fields[4]) / os.sysconf("SC_CLK_TCK")


def laplacian(np, sp, edges, n):
    """L = D - W for unit weights on the given undirected edges (i < j), CSC."""
    i = edges[:, 0].astype(np.int64)
    j = edges[:, 1].astype(np.int64)
    ones = np.ones(len(i))
    w = sp.coo_matrix(
        (np.concatenate([ones, ones]), (np.concatenate([i, j]), np.concatenate([j, i]))),
        shape=(n, n),
    ).tocsc()
    d = np.asarray(w.sum(axis=1)).ravel()
    return (sp.diags(d, format="csc") - w).tocsc()


def blas_info(threadpool_info):
    keys = ("user_api", "internal_api", "version", "num_threads", "architecture", "threading_layer", "filepath")
    return [{k: p.get(k) for k in keys if k in p} for p in threadpool_info()]


def benchmark(args):
    import numpy as np
    import scipy
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla
    from threadpoolctl import threadpool_info, threadpool_limits

    rust_path = os.path.join(args.out, "rust_results.json")
    with open(rust_path) as f:
        rust = json.load(f)
    repeat = args.repeat if args.repeat is not None else rust.get("repeat", 5)

    env_note = {v: os.environ.get(v) for v in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    results = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "sigma": args.sigma,
        "k": 4,
        "repeat": repeat,
        "thread_limit": args.threads,
        "env": env_note,
        "cases": [],
    }
    start_busy, start_wall, start_own = busy_cpu_seconds(), time.perf_counter(), os.times()
    with threadpool_limits(limits=args.threads):
        info = blas_info(threadpool_info)
        results["blas"] = info
        print(f"scipy {scipy.__version__}, numpy {np.__version__}, Python {platform.python_version()}; "
              f"eigsh(L, k=4, sigma={args.sigma:g}, which='LM'), {repeat} repetitions", file=sys.stderr)
        for p in info:
            print("  BLAS (threadpoolctl): " + ", ".join(f"{k}={v}" for k, v in p.items()), file=sys.stderr)
        for v in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
            print(f"  {v} in this process: {env_note[v] if env_note[v] is not None else '(unset)'}", file=sys.stderr)

        for case in rust["cases"]:
            key, n = case["key"], case["n"]
            edges = np.load(case["edges_file"])
            assert edges.dtype == np.uint32 and edges.ndim == 2 and edges.shape[1] == 2, edges.shape
            assert len(edges) == case["laplacian_edges"]
            L = laplacian(np, sp, edges, n)
            del edges
            v0 = np.random.default_rng(20240601).uniform(-0.5, 0.5, n)

            # The factorisation alone, for information (eigsh does the same one internally).
            shifted = (L - args.sigma * sp.identity(n, format="csc")).tocsc()
            t = time.perf_counter()
            lu = sla.splu(shifted)
            factor_s = time.perf_counter() - t
            factor_nnz = int(lu.L.nnz + lu.U.nnz)
            del lu, shifted

            gc.collect()
            rss_before = proc_status_kb("VmRSS")
            hwm_reset = reset_hwm()
            times = []
            vals = vecs = None
            for _ in range(repeat):
                vals = vecs = None
                t = time.perf_counter()
                vals, vecs = sla.eigsh(L, k=4, sigma=args.sigma, which="LM", v0=v0)
                times.append(time.perf_counter() - t)
            hwm = proc_status_kb("VmHWM")
            order = np.argsort(vals)
            vals, vecs = vals[order], vecs[:, order]
            residuals = [float(np.linalg.norm(L @ vecs[:, c] - vals[c] * vecs[:, c])) for c in range(4)]

            fiedler_rust = np.load(case["fiedler_file"])
            u = vecs[:, 1]
            cos = float(abs(u @ fiedler_rust) / (np.linalg.norm(u) * np.linalg.norm(fiedler_rust)))

            med = statistics.median(times)
            r = {
                "key": key,
                "n": n,
                "times": times,
                "median": med,
                "min": min(times),
                "eigenvalues": [float(x) for x in vals],
                "lambda1": float(vals[0]),
                "lambda2": float(vals[1]),
                "residuals": residuals,
                "fiedler_abs_cos": cos,
                "splu_s": factor_s,
                "splu_nnz": factor_nnz,
                "hwm_reset": hwm_reset,
                "peak_delta_mb": (hwm - rss_before) / 1024.0 if (hwm_reset and hwm and rss_before) else None,
            }
            results["cases"].append(r)
            print(f"  {key}: n = {n}, eigsh median {med:.4f} s (min {min(times):.4f}; splu alone {factor_s:.4f} s, "
                  f"{factor_nnz} nonzeros in L+U), lambda1 = {vals[0]:.3e}, lambda2 = {vals[1]:.11e}, "
                  f"|cos(u2, gcfseg)| = {cos:.12f}", file=sys.stderr)
            del L, vals, vecs, u, fiedler_rust
            gc.collect()

    # Cores kept busy by other processes meanwhile (the machine has 2): timings are noisy when
    # this is not near 0.
    end_busy, end_own = busy_cpu_seconds(), os.times()
    own = (end_own.user - start_own.user) + (end_own.system - start_own.system)
    if start_busy is not None and end_busy is not None:
        results["other_load"] = max(0.0, (end_busy - start_busy - own) / (time.perf_counter() - start_wall))
        print(f"  other processes kept {results['other_load']:.2f} cores busy on average during the run", file=sys.stderr)
    path = os.path.join(args.out, "scipy_results.json")
    with open(path, "w") as f:
        json.dump(results, f, indent=1)
    print(f"wrote {path}", file=sys.stderr)


def fmt(x, spec, missing="-"):
    return missing if x is None else format(x, spec)


def table(args):
    def load(name):
        try:
            with open(os.path.join(args.out, name)) as f:
                return json.load(f)
        except (OSError, ValueError) as e:
            print(f"cannot read {name}: {e}")
            return None

    rust, scipy_res = load("rust_results.json"), load("scipy_results.json")
    if rust is None:
        return 1
    scipy_cases = {c["key"]: c for c in (scipy_res or {}).get("cases", [])}

    print()
    print(f"Fiedler vector benchmark: gcfseg (Rust, 1 thread) vs scipy eigsh shift-invert "
          f"(sigma={scipy_res['sigma']:g}, k=4)" if scipy_res else "Fiedler vector benchmark (no scipy results)")
    if scipy_res:
        print(f"  scipy {scipy_res['scipy']}, numpy {scipy_res['numpy']}, Python {scipy_res['python']}, "
              f"BLAS thread limit {scipy_res['thread_limit']}; medians of {scipy_res['repeat']} runs "
              f"(gcfseg: {rust['repeat']} runs)")
        for p in scipy_res.get("blas", []):
            print("  BLAS: " + ", ".join(f"{k}={p[k]}" for k in ("internal_api", "version", "architecture", "num_threads", "threading_layer") if k in p)
                  + f" ({p.get('filepath', '?')})")
        env = scipy_res.get("env", {})
        print("  scipy process: OPENBLAS_CORETYPE=" + str(env.get("OPENBLAS_CORETYPE") or "(unset)")
              + ", OPENBLAS_L2_SIZE=" + str(env.get("OPENBLAS_L2_SIZE") or "(unset)"))
    print("  gcfseg time: smallest_nonzero_eigenpairs(3 pairs), grounded Cholesky included; "
          "scipy time: eigsh, its SuperLU factorisation included")
    print("  1-|cos u2|: angle between the two Fiedler vectors; peak MB: the gcfseg child process's peak RSS")
    print("  (in parentheses: its growth over the RSS just before the solve); segment: whole fiedler_segment, defaults")
    print()

    header = ["mesh", "n", "gcfseg med (s)", "gcfseg min (s)", "scipy med (s)", "ratio sp/gc",
              "lambda2 gcfseg", "lambda2 scipy", "rel diff", "1-|cos u2|", "gcfseg peak MB", "segment med (s)"]
    rows = []
    for c in rust["cases"]:
        s = scipy_cases.get(c["key"])
        ratio = s["median"] / c["eig_median"] if s else None
        rel = abs(c["lambda2"] - s["lambda2"]) / abs(s["lambda2"]) if s else None
        peak = fmt(c.get("child_peak_rss_mb"), ".1f") + " (+" + fmt(c.get("solve_peak_delta_mb"), ".1f", "?") + ")"
        rows.append([
            f"{c['mesh']}" + (f" x{c['subdivisions']} subdiv" if c["subdivisions"] else ""),
            str(c["n"]),
            fmt(c["eig_median"], ".4f"),
            fmt(c["eig_min"], ".4f"),
            fmt(s and s["median"], ".4f"),
            fmt(ratio, ".2f"),
            fmt(c["lambda2"], ".11e"),
            fmt(s and s["lambda2"], ".11e"),
            fmt(rel, ".2e"),
            fmt(s and max(0.0, 1.0 - s["fiedler_abs_cos"]), ".1e"),
            peak,
            fmt(c["seg_median"], ".4f"),
        ])
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    line = lambda cells: "| " + " | ".join(x.rjust(w) if i else x.ljust(w) for i, (x, w) in enumerate(zip(cells, widths))) + " |"
    print(line(header))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in rows:
        print(line(r))
    print()

    # Sanity: both sides must have solved the same problem.
    sane = True
    for c in rust["cases"]:
        s = scipy_cases.get(c["key"])
        if not s:
            print(f"  WARNING {c['key']}: no scipy result")
            sane = False
            continue
        rels = [abs(a - b) / abs(b) for a, b in zip(c["eigenvalues"], s["eigenvalues"][1:])]
        ok = max(rels) <= LAMBDA_AGREEMENT and abs(s["lambda1"]) <= 1e-8
        sane &= ok
        print(f"  {'check ok' if ok else 'WARNING'} {c['key']}: relative differences of lambda2..4 "
              + ", ".join(f"{x:.1e}" for x in rels) + f"; scipy lambda1 = {s['lambda1']:.1e}; "
              f"scipy eigsh peak +{fmt(s.get('peak_delta_mb'), '.1f', '?')} MB, splu alone {s['splu_s']:.3f} s")
    print()

    # Goals (informational).
    both = [(c, scipy_cases[c["key"]]) for c in rust["cases"] if c["key"] in scipy_cases]
    ratios = [s["median"] / c["eig_median"] for c, s in both]
    g1 = bool(ratios) and len(both) == len(rust["cases"]) and all(r >= GOAL_RATIO for r in ratios)
    big = max(rust["cases"], key=lambda c: c["n"])
    g2 = big["n"] >= 90000 and big["eig_median"] < GOAL_100K_SECONDS
    peaks = [c.get("child_peak_rss_mb") for c in rust["cases"]]
    g3 = all(p is not None and p < GOAL_PEAK_MB for p in peaks)
    verdict = lambda ok: "PASS" if ok else "FAIL"
    print(f"GOAL {verdict(g1)}: scipy/gcfseg ratio >= {GOAL_RATIO:g} at every size "
          f"(ratios: {', '.join(f'{r:.2f}' for r in ratios) or 'none'})")
    print(f"GOAL {verdict(g2)}: ~100k Fiedler vector under {GOAL_100K_SECONDS:g} s "
          f"({big['mesh']}, n = {big['n']}: median {big['eig_median']:.4f} s)")
    print(f"GOAL {verdict(g3)}: peak under {GOAL_PEAK_MB:g} MB at every size "
          f"(gcfseg child peak RSS: {', '.join(fmt(p, '.1f') for p in peaks)} MB)")
    loads = [("gcfseg", rust.get("other_load")), ("scipy", (scipy_res or {}).get("other_load"))]
    busy = [f"{name} {l:.2f}" for name, l in loads if l is not None and l > 0.15]
    if busy:
        print("NOTE: other processes kept cores busy during the runs (" + ", ".join(busy)
              + " cores on average; the machine has 2): the timings are noisy, run again on an idle machine")
    if not sane:
        print("NOTE: the sanity checks above failed: the comparison is not valid")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "out"))
    ap.add_argument("--repeat", type=int, default=None, help="default: the Rust side's repeat count")
    ap.add_argument("--sigma", type=float, default=-1e-5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--table", action="store_true", help="print the comparison of both result files")
    args = ap.parse_args()
    if args.repeat is not None and args.repeat < 1:
        ap.error("--repeat must be at least 1")
    if args.table:
        sys.exit(table(args))
    benchmark(args)


if __name__ == "__main__":
    main()
