#!/usr/bin/env bash
# The C API tests: builds the cdylib, checks that include/gcfseg.h compiles on its own as C and
# as C++, compiles and runs tests/c/test_api.c natively, under valgrind and under ASan + UBSan,
# runs the hostile-input catalogue tests/c/test_hostile.c natively, under ASan + UBSan and
# (without its heavy cases) under valgrind, builds and runs the README's C example and
# examples/c/segment_off.c, and checks that the shared library exports exactly the functions the
# header declares.
#
# Run from the project root:  bash tests/run_c_tests.sh
# Needs cargo, cc, c++, nm and valgrind (valgrind is installed with apt-get when missing and
# the script runs as root). Every check runs even after an earlier one failed (unless it
# depends on it); the script exits non-zero when any failed, listing them at the end.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
LIB_DIR="$ROOT/target/release"
LIB="$LIB_DIR/libgcfseg.so"
OUT="$ROOT/build/c"
HEADER="include/gcfseg.h"
START=$SECONDS
FAILURES=()

section() {
    printf '\n==== %s ====\n' "$*"
}

failed() {
    FAILURES+=("$*")
    printf 'FAILED: %s\n' "$*"
}

die() {
    printf 'FAILED: %s\n' "$*" >&2
    exit 1
}

finish() {
    section "summary"
    if [ -f "$OUT/test_api.log" ]; then
        grep -E '^[0-9]+ passed, [0-9]+ failed$' "$OUT/test_api.log" || true
    fi
    if [ -f "$OUT/test_hostile.log" ]; then
        grep -E '^[0-9]+ cases ran, [0-9]+ ended as expected$' "$OUT/test_hostile.log" || true
    fi
    if [ ${#FAILURES[@]} -gt 0 ]; then
        printf '%d check(s) FAILED:\n' "${#FAILURES[@]}"
        printf '  - %s\n' "${FAILURES[@]}"
        printf 'run_c_tests.sh: FAILED after %ds\n' "$((SECONDS - START))"
        exit 1
    fi
    printf 'run_c_tests.sh: all C API checks passed in %ds\n' "$((SECONDS - START))"
}

section "tools"
for tool in cargo cc c++ nm; do
    command -v "$tool" >/dev/null || die "$tool not found"
done
if ! command -v valgrind >/dev/null; then
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
        echo "valgrind missing: installing it with apt-get"
        DEBIAN_FRONTEND=noninteractive apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind
    else
        die "valgrind not found (install it: apt-get install valgrind)"
    fi
fi
cc --version | head -n 1
c++ --version | head -n 1
valgrind --version

section "cargo build --release -p gcfseg-capi --lib"
cargo build --release -p gcfseg-capi --lib
[ -f "$LIB" ] || die "$LIB was not built"
mkdir -p "$OUT"

section "the header on its own: C99, C11, C++11"
HEADER_OK=1
if cc -std=c99 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c "$HEADER"; then
    echo "C99: ok"
else
    HEADER_OK=0
    failed "$HEADER does not compile on its own as C99 (cc -std=c99 -fsyntax-only -x c)"
fi
if cc -std=c11 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c "$HEADER"; then
    echo "C11: ok"
else
    HEADER_OK=0
    failed "$HEADER does not compile on its own as C11"
fi
if c++ -std=c++11 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c++ "$HEADER"; then
    echo "C++11: ok"
else
    HEADER_OK=0
    failed "$HEADER does not compile on its own as C++11 (c++ -std=c++11 -fsyntax-only -x c++)"
fi

section "compile tests/c/test_api.c"
rm -f "$OUT/test_api" "$OUT/test_api.log" "$OUT/test_api.valgrind.log"
if cc -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g \
    -Iinclude tests/c/test_api.c -o "$OUT/test_api" \
    -L"$LIB_DIR" -lgcfseg -lpthread -lm -Wl,-rpath,"$LIB_DIR"; then
    echo "built $OUT/test_api"
else
    failed "tests/c/test_api.c does not compile"
fi

if [ -x "$OUT/test_api" ]; then
    section "run test_api"
    t0=$SECONDS
    status=0
    "$OUT/test_api" >"$OUT/test_api.log" 2>&1 || status=$?
    cat "$OUT/test_api.log"
    if [ "$status" -ne 0 ]; then
        failed "test_api exited with status $status"
    elif ! grep -Eq '^[0-9]+ passed, 0 failed$' "$OUT/test_api.log"; then
        failed "test_api did not print 'N passed, 0 failed'"
    fi
    echo "(native run: $((SECONDS - t0))s)"

    section "run test_api under valgrind (memcheck, definite and indirect leaks are errors)"
    t0=$SECONDS
    status=0
    valgrind --leak-check=full --errors-for-leak-kinds=definite,indirect \
        --show-leak-kinds=definite,indirect --error-exitcode=1 --quiet \
        "$OUT/test_api" >"$OUT/test_api.valgrind.log" 2>&1 || status=$?
    # The test's own output (section headings, failures) and valgrind's reports ("==pid==").
    grep -E '^(FAIL|==[0-9]+==|[0-9]+ passed)' "$OUT/test_api.valgrind.log" || true
    if [ "$status" -ne 0 ]; then
        failed "under valgrind: exit status $status (memory errors, leaks or failed checks; see $OUT/test_api.valgrind.log)"
    elif ! grep -Eq '^[0-9]+ passed, 0 failed$' "$OUT/test_api.valgrind.log"; then
        failed "test_api under valgrind did not print 'N passed, 0 failed'"
    else
        echo "valgrind: no errors, no definite or indirect leaks"
    fi
    echo "(valgrind run: $((SECONDS - t0))s)"

    section "run test_api under AddressSanitizer + UBSan"
    t0=$SECONDS
    status=0
    if cc -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g -fsanitize=address,undefined \
        -fno-omit-frame-pointer -fno-sanitize-recover=undefined \
        -Iinclude tests/c/test_api.c -o "$OUT/test_api_asan" \
        -L"$LIB_DIR" -lgcfseg -lpthread -lm -Wl,-rpath,"$LIB_DIR"; then
        ASAN_OPTIONS=detect_leaks=1:exitcode=1 "$OUT/test_api_asan" >"$OUT/test_api.asan.log" 2>&1 || status=$?
        grep -E '^(FAIL|[0-9]+ passed)|Sanitizer|runtime error' "$OUT/test_api.asan.log" | head -n 40 || true
        if [ "$status" -ne 0 ] || ! grep -Eq '^[0-9]+ passed, 0 failed$' "$OUT/test_api.asan.log"; then
            failed "test_api under ASan + UBSan: exit status $status (see $OUT/test_api.asan.log)"
        fi
    else
        failed "tests/c/test_api.c does not compile with -fsanitize=address,undefined"
    fi
    echo "(ASan run: $((SECONDS - t0))s)"
fi

section "the hostile-input catalogue tests/c/test_hostile.c: native, ASan + UBSan, valgrind"
# Each case: a misuse or an odd mesh with its exact status and message, or its documented result.
rm -f "$OUT"/test_hostile "$OUT"/test_hostile_asan "$OUT"/test_hostile*.log
hostile_run() { # name, log, command...: the run must exit 0 and print "N cases ran, N ended as expected"
    local name="$1" log="$2"
    shift 2
    local t0=$SECONDS status=0
    "$@" >"$log" 2>&1 || status=$?
    grep -Ev '^ok ' "$log" || true
    if [ "$status" -ne 0 ]; then
        failed "test_hostile ($name): exit status $status (see $log)"
    elif ! grep -Eq '^([0-9]+) cases ran, \1 ended as expected$' "$log"; then
        failed "test_hostile ($name): not every case ended as expected (see $log)"
    fi
    echo "($name: $((SECONDS - t0))s)"
}
if cc -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g \
    -Iinclude tests/c/test_hostile.c -o "$OUT/test_hostile" \
    -L"$LIB_DIR" -lgcfseg -lpthread -lm -Wl,-rpath,"$LIB_DIR"; then
    hostile_run native "$OUT/test_hostile.log" "$OUT/test_hostile"
    # valgrind: the catalogue without its heavy cases (--light: dense eigen solves take a second
    # each under valgrind; they run natively and under ASan); definite and indirect leaks are errors.
    hostile_run "valgrind, --light" "$OUT/test_hostile.valgrind.log" \
        valgrind --leak-check=full --errors-for-leak-kinds=definite,indirect \
        --show-leak-kinds=definite,indirect --error-exitcode=1 --quiet "$OUT/test_hostile" --light
    grep -E '^==[0-9]+==' "$OUT/test_hostile.valgrind.log" | head -n 40 || true
else
    failed "tests/c/test_hostile.c does not compile"
fi
# AddressSanitizer + UBSan on the C side (the library's allocations go through the sanitizer's
# malloc: leaks, double frees and out-of-bounds writes into the caller's buffers are caught).
if cc -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g -fsanitize=address,undefined \
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined \
    -Iinclude tests/c/test_hostile.c -o "$OUT/test_hostile_asan" \
    -L"$LIB_DIR" -lgcfseg -lpthread -lm -Wl,-rpath,"$LIB_DIR" 2>"$OUT/test_hostile_asan.build.log"; then
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=1 \
        hostile_run "ASan + UBSan" "$OUT/test_hostile.asan.log" "$OUT/test_hostile_asan"
else
    cat "$OUT/test_hostile_asan.build.log"
    failed "tests/c/test_hostile.c does not compile with -fsanitize=address,undefined"
fi

section "the README's C example compiles and runs"
awk '/^```c$/{f=1;next} /^```$/{f=0} f' README.md >"$OUT/readme_example.c"
if [ ! -s "$OUT/readme_example.c" ]; then
    failed "no C example found in README.md"
elif cc -std=c99 -Wall -Wextra -Werror -pedantic -Iinclude "$OUT/readme_example.c" -o "$OUT/readme_example" \
    -L"$LIB_DIR" -lgcfseg -Wl,-rpath,"$LIB_DIR" && "$OUT/readme_example" | tee "$OUT/readme_example.log" \
    && grep -q "^2 segments" "$OUT/readme_example.log"; then
    echo "README example: ok"
else
    failed "the README's C example does not build, run, or print 2 segments"
fi

section "the C example examples/c/segment_off.c compiles and runs"
# An OFF file in, both methods with k = 0, one face label per line out (decimated-knight: 1000).
rm -f "$OUT/segment_off" "$OUT/segment_off.labels"
if cc -std=c99 -Wall -Wextra -Werror -pedantic -O1 -Iinclude examples/c/segment_off.c -o "$OUT/segment_off" \
    -L"$LIB_DIR" -lgcfseg -Wl,-rpath,"$LIB_DIR" \
    && "$OUT/segment_off" tests/data/decimated-knight.off "$OUT/segment_off.labels" \
    && [ "$(wc -l <"$OUT/segment_off.labels")" -eq 1000 ]; then
    echo "examples/c/segment_off.c: ok"
else
    failed "examples/c/segment_off.c does not build, run, or write 1000 face labels"
fi

section "exported symbols == functions declared in the header"
# The header's functions: the preprocessor strips the comments, leaving the declarations;
# a name directly followed by "(" is a function (the callback typedef is "(*gcfseg_progress_fn)").
cc -E -P -x c "$HEADER" | grep -oE '\bgcfseg_[A-Za-z0-9_]+[[:space:]]*\(' |
    sed -E 's/[[:space:]]*\($//' | sort -u >"$OUT/header_functions.txt"
nm -D --defined-only "$LIB" | awk '$2 == "T" { print $3 }' | sort -u >"$OUT/exported_functions.txt"
if [ ! -s "$OUT/header_functions.txt" ]; then
    failed "no function declaration found in $HEADER"
elif diff -u --label "declared in $HEADER" --label "exported by libgcfseg.so (nm -D, T)" \
    "$OUT/header_functions.txt" "$OUT/exported_functions.txt"; then
    echo "$(wc -l <"$OUT/header_functions.txt") functions, the same in both:"
    sed 's/^/  /' "$OUT/header_functions.txt"
else
    failed "the functions exported by $LIB differ from those declared in $HEADER (diff above)"
fi

finish
