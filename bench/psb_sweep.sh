#!/usr/bin/env bash
# Sweep (not a test) over the PSB dev set: `gcfseg segment ID.off --method M -k 0` on every
# mesh listed in ids.txt, for each method, with the defaults otherwise. Prints one line per
# run (id, method, ok/exit status, seconds, the error if any), then per method the failures
# and the median seconds. Exit status 0 when nothing failed, 1 otherwise.
#
#   bench/psb_sweep.sh [DIR] [--methods gcf,fiedler] [--ids 30,146,365] [--every N] [-- EXTRA]
#
# DIR defaults to ~/.cache/gcfseg/psb-dev (off/ID.off, ids.txt). --every N runs every N-th id
# only (a sample). EXTRA options go to every `gcfseg segment`. The binary is
# $CARGO_TARGET_DIR/release/gcfseg (built here when missing); outputs go to a temporary folder.
# The data is academic-use only: nothing from it belongs in the repository.
set -uo pipefail
cd "$(dirname "$0")/.."

DIR="$HOME/.cache/gcfseg/psb-dev"
METHODS="gcf,fiedler"
IDS=""
EVERY=1
EXTRA=()
while [ $# -gt 0 ]; do
    case "$1" in
        --methods) METHODS="${2:?--methods needs a list}"; shift 2 ;;
        --methods=*) METHODS="${1#--methods=}"; shift ;;
        --ids) IDS="${2:?--ids needs a list}"; shift 2 ;;
        --ids=*) IDS="${1#--ids=}"; shift ;;
        --every) EVERY="${2:?--every needs a number}"; shift 2 ;;
        --every=*) EVERY="${1#--every=}"; shift ;;
        -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
        --) shift; EXTRA=("$@"); break ;;
        -*) echo "unknown argument: $1" >&2; exit 2 ;;
        *) DIR="$1"; shift ;;
    esac
done
case "$EVERY" in ''|*[!0-9]*|0) echo "--every must be a positive integer" >&2; exit 2 ;; esac
[ -f "$DIR/ids.txt" ] || { echo "$DIR/ids.txt not found (the PSB dev set's layout: off/ID.off, ids.txt)" >&2; exit 2; }

TARGET="${CARGO_TARGET_DIR:-target}"
BIN="$TARGET/release/gcfseg"
if [ ! -x "$BIN" ]; then
    cargo build --release -p gcfseg-cli >&2 || exit 2
fi
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT

if [ -n "$IDS" ]; then
    mapfile -t ids < <(tr ',' '\n' <<<"$IDS")
else
    mapfile -t ids < <(awk 'NF' "$DIR/ids.txt")
fi

failed=0
for method in ${METHODS//,/ }; do
    : >"$OUT/times.$method"
    : >"$OUT/failures.$method"
    i=0
    for id in "${ids[@]}"; do
        i=$((i + 1))
        [ $(((i - 1) % EVERY)) -eq 0 ] || continue
        start=$(date +%s.%N)
        "$BIN" segment "$DIR/off/$id.off" --method "$method" -k 0 -o "$OUT/run" "${EXTRA[@]}" \
            >"$OUT/stdout" 2>"$OUT/stderr"
        rc=$?
        seconds=$(echo "$(date +%s.%N) - $start" | bc)
        echo "$seconds" >>"$OUT/times.$method"
        if [ "$rc" -eq 0 ]; then
            printf '%s\t%s\tok\t%.1f s\n' "$id" "$method" "$seconds"
        else
            error=$(grep -m1 'error' "$OUT/stderr" || tail -n1 "$OUT/stderr")
            printf '%s\t%s\texit %d\t%.1f s\t%s\n' "$id" "$method" "$rc" "$seconds" "$error"
            printf '%s\t%s\n' "$id" "$error" >>"$OUT/failures.$method"
            failed=1
        fi
        rm -rf "$OUT/run"
    done
done

echo
for method in ${METHODS//,/ }; do
    runs=$(wc -l <"$OUT/times.$method")
    median=$(sort -g "$OUT/times.$method" | awk '{a[NR]=$1} END {if (NR == 0) print "-"; else if (NR % 2) printf "%.1f", a[(NR+1)/2]; else printf "%.1f", (a[NR/2]+a[NR/2+1])/2}')
    nfail=$(wc -l <"$OUT/failures.$method")
    echo "$method: $runs meshes, $nfail failed, median $median s"
    sed 's/^/    failed: /' "$OUT/failures.$method"
done
exit "$failed"
