#!/usr/bin/env bash
# Bounded fuzz run of the C API (a stable-toolchain property-testing loop; cargo-fuzz needs
# nightly): random near-valid and corrupted meshes, random parameters and buffer lengths,
# progress callbacks that cancel, refinements, checked against the API's invariants
# (capi/examples/fuzz_ffi.rs, capi/tests/fuzz_core/mod.rs).
#
#   bench/run_fuzz.sh [--seconds N] [--seed S]     (defaults: 60 s, a seed from the clock)
#
# Prints the seed, the iteration count and the statuses seen. Exits 1 on a finding (a panic
# caught as GCFSEG_INTERNAL_ERROR, or a broken invariant) and on a crash, naming the seed and
# iteration to replay:  cargo run --release -p gcfseg-capi --example fuzz_ffi -- --seed S --only I
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SECONDS_ARG=60
SEED=""
while [ $# -gt 0 ]; do
    case "$1" in
        --seconds) SECONDS_ARG="$2"; shift 2 ;;
        --seed) SEED="$2"; shift 2 ;;
        *) echo "usage: $0 [--seconds N] [--seed S]" >&2; exit 2 ;;
    esac
done
[ -n "$SEED" ] || SEED=$(date +%s%N)
mkdir -p bench/out
STATE=bench/out/fuzz_state.txt
cargo build --release -p gcfseg-capi --example fuzz_ffi
status=0
target/release/examples/fuzz_ffi --seconds "$SECONDS_ARG" --seed "$SEED" --state "$STATE" || status=$?
if [ "$status" -gt 1 ]; then
    read -r seed iteration <"$STATE" || true
    echo "run_fuzz.sh: CRASH (exit status $status) in seed $seed iteration $iteration"
    echo "replay: cargo run --release -p gcfseg-capi --example fuzz_ffi -- --seed $seed --only $iteration"
    exit 1
elif [ "$status" -eq 1 ]; then
    echo "run_fuzz.sh: findings (above); replay one with --seed $SEED --only I"
    exit 1
fi
echo "run_fuzz.sh: no finding"
