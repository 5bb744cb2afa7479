#!/usr/bin/env bash
# Builds the cdylib, compiles and runs the C API test (tests/c/test_api.c) natively and under
# valgrind, checks that include/gcfseg.h stands alone as C and as C++, and that the shared
# library exports exactly the functions the header declares.
#
# Run from the project root:  bash tests/run_c_tests.sh
# Needs cargo, cc, c++, nm and valgrind (installed with apt-get when missing and running as
# root). Exits non-zero on the first failure.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
LIB_DIR="$ROOT/target/release"
LIB="$LIB_DIR/libgcfseg.so"
OUT="$ROOT/build/c"
HEADER="$ROOT/include/gcfseg.h"
START=$SECONDS

section() {
    printf '\n==== %s ====\n' "$*"
}

fail() {
    printf 'FAILED: %s\n' "$*" >&2
    exit 1
}

trap 'status=$?; if [ $status -ne 0 ]; then printf "\nrun_c_tests.sh: FAILED (exit %d) after %ds\n" "$status" "$((SECONDS - START))" >&2; fi' EXIT

section "tools"
for tool in cargo cc c++ nm; do
    command -v "$tool" >/dev/null || fail "$tool not found"
done
if ! command -v valgrind >/dev/null; then
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
        echo "valgrind missing: installing it with apt-get"
        DEBIAN_FRONTEND=noninteractive apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind
    else
        fail "valgrind not found (install it: apt-get install valgrind)"
    fi
fi
cc --version | head -n 1
c++ --version | head -n 1
valgrind --version

section "cargo build --release --lib"
cargo build --release --lib
[ -f "$LIB" ] || fail "$LIB was not built"

section "header stands alone (C99, C11, C++11)"
cc -std=c99 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c "$HEADER"
cc -std=c11 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c "$HEADER"
c++ -std=c++11 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c++ "$HEADER"
echo "ok"

section "compile tests/c/test_api.c"
mkdir -p "$OUT"
cc -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g \
    -Iinclude tests/c/test_api.c -o "$OUT/test_api" \
    -L"$LIB_DIR" -lgcfseg -lpthread -lm -Wl,-rpath,"$LIB_DIR"
echo "built $OUT/test_api"

section "run test_api"
t0=$SECONDS
"$OUT/test_api" | tee "$OUT/test_api.log"
grep -Eq '^[0-9]+ passed, 0 failed$' "$OUT/test_api.log" || fail "test_api did not report 0 failures"
echo "(native run: $((SECONDS - t0))s)"

section "run test_api under valgrind"
t0=$SECONDS
valgrind --leak-check=full --errors-for-leak-kinds=definite,indirect \
    --show-leak-kinds=definite,indirect --error-exitcode=1 --quiet \
    "$OUT/test_api" >"$OUT/test_api.valgrind.log" 2>&1 ||
    { cat "$OUT/test_api.valgrind.log"; fail "valgrind reported errors or the test failed"; }
grep -E '^[0-9]+ passed, [0-9]+ failed$' "$OUT/test_api.valgrind.log"
grep -Eq '^[0-9]+ passed, 0 failed$' "$OUT/test_api.valgrind.log" ||
    { cat "$OUT/test_api.valgrind.log"; fail "test_api under valgrind did not report 0 failures"; }
echo "valgrind: no errors, no definite or indirect leaks ($((SECONDS - t0))s)"

section "exported symbols == functions declared in the header"
# Functions declared in the header: comments are stripped by the preprocessor, so only the
# declarations remain (the typedef of the callback, "(*gcfseg_progress_fn)", is not a call).
cc -E -P -x c "$HEADER" | grep -oE '\bgcfseg_[A-Za-z0-9_]+[[:space:]]*\(' |
    sed -E 's/[[:space:]]*\($//' | sort -u >"$OUT/header_functions.txt"
nm -D --defined-only "$LIB" | awk '$2 == "T" { print $3 }' | sort -u >"$OUT/exported_functions.txt"
[ -s "$OUT/header_functions.txt" ] || fail "no function found in the header"
if ! diff -u "$OUT/header_functions.txt" "$OUT/exported_functions.txt"; then
    fail "the library's exported functions (+) differ from the header's (-)"
fi
echo "$(wc -l <"$OUT/header_functions.txt") functions, identical:"
sed 's/^/  /' "$OUT/header_functions.txt"

section "summary"
grep -E '^[0-9]+ passed, [0-9]+ failed$' "$OUT/test_api.log"
echo "all C API checks passed in $((SECONDS - START))s"
