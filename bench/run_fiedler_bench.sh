#!/usr/bin/env bash
# Benchmark (not a test) of the Fiedler vector: gcfseg against scipy's ARPACK (eigsh,
# shift-invert), on the same three problems (~10k, ~40k, ~100k vertices), then a table and the
# project's goals as PASS/FAIL. The goals are informational: the exit code is 0 whatever they
# say, and non-zero only when a stage could not run.
#
#   bench/run_fiedler_bench.sh [--repeat N]      (N timed runs per size and side, default 5)
#
# Intermediate files (edge lists, Fiedler vectors, JSON results) go to bench/out (gitignored);
# the Python side runs in .venv (created here with numpy, scipy, threadpoolctl from PyPI).
set -euo pipefail
cd "$(dirname "$0")/.."

REPEAT=5
while [ $# -gt 0 ]; do
    case "$1" in
        --repeat) REPEAT="${2:?--repeat needs a number}"; shift 2 ;;
        --repeat=*) REPEAT="${1#--repeat=}"; shift ;;
        -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
        *) echo "unknown argument: $1 (usage: $0 [--repeat N])" >&2; exit 2 ;;
    esac
done
case "$REPEAT" in ''|*[!0-9]*|0) echo "--repeat must be a positive integer" >&2; exit 2 ;; esac

OUT=bench/out
mkdir -p "$OUT"
rm -f "$OUT/rust_results.json" "$OUT/scipy_results.json"
status=0

# Python environment.
if [ ! -x .venv/bin/python ]; then
    echo "== creating .venv" >&2
    python3 -m venv .venv
fi
if ! .venv/bin/python -c 'import numpy, scipy, threadpoolctl' 2>/dev/null; then
    echo "== installing numpy scipy threadpoolctl into .venv" >&2
    .venv/bin/pip install --quiet numpy scipy threadpoolctl
fi

# Rust side: each size in its own child process (peak memory per size).
echo "== gcfseg: cargo run --release --example bench_fiedler -- --repeat $REPEAT --out $OUT" >&2
if ! cargo run --release --example bench_fiedler -- --repeat "$REPEAT" --out "$OUT"; then
    echo "== the Rust benchmark failed" >&2
    status=1
fi
if [ ! -s "$OUT/rust_results.json" ]; then
    echo "== no Rust results: nothing to compare" >&2
    exit 1
fi

# scipy side. Some machines here set OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE (for old OpenBLAS
# builds); they slow a current numpy/scipy, so both are unset for this command alone.
for v in OPENBLAS_CORETYPE OPENBLAS_L2_SIZE; do
    if [ -n "${!v+x}" ]; then
        echo "== note: $v=${!v} is set here; unset for the scipy command only" >&2
    fi
done
PYCMD=(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE
       OMP_NUM_THREADS=2 OPENBLAS_NUM_THREADS=2 MKL_NUM_THREADS=2
       .venv/bin/python bench/scipy_fiedler.py --repeat "$REPEAT" --threads 2 --out "$OUT")
echo "== scipy: ${PYCMD[*]}" >&2
if ! "${PYCMD[@]}"; then
    echo "== the scipy benchmark failed" >&2
    status=1
fi

# The table and the goals (PASS/FAIL does not change the exit code).
.venv/bin/python bench/scipy_fiedler.py --table --out "$OUT" || status=1
exit "$status"
