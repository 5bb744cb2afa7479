#!/usr/bin/env bash
# The C++ tests: include/gcfseg.hpp (the wrapper) and include/gcfseg_openmesh.hpp (the OpenMesh
# adapter), built against the freshly built target/release/libgcfseg.so.
#
#   bash tests/run_cpp_tests.sh
#
# 1. installs what it needs when missing (as root, with apt-get): g++, cmake, pkg-config,
#    valgrind, libopenmesh-dev (Debian's OpenMesh 9.0, the reference);
# 2. cargo build --release -p gcfseg-capi --lib (a no-op when the library is fresh);
# 3. compiles each header on its own: gcfseg.h as C++11/14/17, gcfseg.hpp as C++17 and C++20,
#    with and without exceptions (and checks that C++14 gets its one-line #error),
#    gcfseg_openmesh.hpp as C++17 and C++20;
# 4. configures tests/cpp with CMake and runs CTest: the wrapper against direct C calls, the
#    wrapper without exceptions, the ABI-mismatch check, the OpenMesh adapter, cross-checks
#    of OpenMesh-loaded real meshes (OFF, PLY, STL, OBJ) against pymeshlab-loaded ones
#    segmented through the Python binding, and valgrind and ASan/UBSan runs of the wrapper
#    and adapter tests;
# 5. installs the CMake package into a scratch prefix and builds the README's C++ example
#    against it twice, with find_package(gcfseg COMPONENTS openmesh) and with pkg-config,
#    then runs it on a real mesh;
# 6. builds examples/cpp/openmesh_segment.cpp with g++ and runs it on a real mesh.
# The cross-checks need the project's .venv (pymeshlab and the binding); when it is missing,
# tests/run_python_tests.sh --collect-only sets it up (and collects, without running, the
# Python tests). Every step runs even after an earlier one failed (unless it depends on it);
# the script exits non-zero when any failed, listing them at the end.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
LIB="$ROOT/target/release/libgcfseg.so"
OUT="$ROOT/build/cpp"
VENV_PY="$ROOT/.venv/bin/python"
START=$SECONDS
FAILURES=()

section() { printf '\n==== %s ====\n' "$*"; }
failed() { FAILURES+=("$*"); printf 'FAILED: %s\n' "$*"; }
die() { printf 'run_cpp_tests.sh: FAILED: %s\n' "$*" >&2; exit 1; }

finish() {
    section "summary"
    if [ ${#FAILURES[@]} -gt 0 ]; then
        printf '%d check(s) FAILED:\n' "${#FAILURES[@]}"
        printf '  - %s\n' "${FAILURES[@]}"
        printf 'run_cpp_tests.sh: FAILED after %ds\n' "$((SECONDS - START))"
        exit 1
    fi
    printf 'run_cpp_tests.sh: all C++ checks passed in %ds\n' "$((SECONDS - START))"
}

section "tools"
need=()
command -v g++ >/dev/null || need+=(g++)
command -v cmake >/dev/null || need+=(cmake)
command -v pkg-config >/dev/null || need+=(pkg-config)
command -v valgrind >/dev/null || need+=(valgrind)
[ -f /usr/include/OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh ] || need+=(libopenmesh-dev)
if [ ${#need[@]} -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
        die "needs the Debian package(s) ${need[*]} (run as root, or: apt-get install ${need[*]})"
    fi
    echo "apt-get install ${need[*]}"
    export DEBIAN_FRONTEND=noninteractive
    # Other jobs may hold the dpkg lock for a while: wait for it rather than fail.
    apt-get -o DPkg::Lock::Timeout=600 update -qq
    apt-get -o DPkg::Lock::Timeout=600 install -y -qq "${need[@]}" >/dev/null
fi
if ! command -v cargo >/dev/null; then
    [ -x "$HOME/.cargo/bin/cargo" ] && export PATH="$HOME/.cargo/bin:$PATH" || die "cargo not found"
fi
g++ --version | head -n 1
cmake --version | head -n 1
valgrind --version
echo "OpenMesh $(dpkg-query -W -f '${Version}' libopenmesh-dev 2>/dev/null || echo '(not from dpkg)')"

section "cargo build --release -p gcfseg-capi --lib"
cargo build --release -p gcfseg-capi --lib
[ -f "$LIB" ] || die "$LIB was not built"
mkdir -p "$OUT"

section "each header on its own"
header_check() { # LABEL EXPECT(ok|error) FLAGS... HEADER
    local label=$1 expect=$2
    shift 2
    if g++ -fsyntax-only -Wall -Wextra -Wpedantic -Werror -Iinclude -x c++ "$@" 2>"$OUT/header.err"; then
        if [ "$expect" = ok ]; then echo "$label: ok"; else failed "$label: compiled, expected an #error"; fi
    elif [ "$expect" = error ] && grep -q 'needs C++17' "$OUT/header.err"; then
        echo "$label: refused with: $(grep -o 'gcfseg.hpp needs C++17[^"]*' "$OUT/header.err" | head -n 1)"
    else
        cat "$OUT/header.err"
        failed "$label does not compile on its own"
    fi
}
for std in c++11 c++14 c++17; do
    header_check "gcfseg.h as ${std^^}" ok -std=$std include/gcfseg.h
done
header_check "gcfseg.hpp as C++14" error -std=c++14 include/gcfseg.hpp
for std in c++17 c++20; do
    header_check "gcfseg.hpp as ${std^^}" ok -std=$std include/gcfseg.hpp
    header_check "gcfseg.hpp as ${std^^} -fno-exceptions" ok -std=$std -fno-exceptions include/gcfseg.hpp
    header_check "gcfseg_openmesh.hpp as ${std^^}" ok -std=$std include/gcfseg_openmesh.hpp
done
# (gcfseg_openmesh.hpp needs exceptions: OpenMesh's own headers use them.)

section "Python side of the cross-checks (.venv: pymeshlab, the binding)"
PY=""
if [ -x "$VENV_PY" ] && "$VENV_PY" -c "import numpy, pymeshlab, gcfseg" 2>/dev/null; then
    PY="$VENV_PY"
elif bash tests/run_python_tests.sh --collect-only -q >"$OUT/venv_setup.log" 2>&1; then
    PY="$VENV_PY"
else
    tail -n 20 "$OUT/venv_setup.log"
    failed ".venv could not be set up (tests/run_python_tests.sh --collect-only; see $OUT/venv_setup.log): cross-checks not run"
fi
if [ -n "$PY" ]; then
    GCFSEG_LIBRARY="$LIB" "$PY" -c "from importlib.metadata import version; import gcfseg
print('pymeshlab', version('pymeshlab'), '| gcfseg binding', gcfseg.__version__, 'on', gcfseg.library_path)"
fi

section "CMake: configure and build tests/cpp"
BUILT=0
if cmake -S . -B "$OUT/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGCFSEG_LIBRARY="$LIB" \
        -DGCFSEG_BUILD_TESTS=ON -DGCFSEG_TEST_PYTHON="$PY" >"$OUT/configure.log" 2>&1 \
    && cmake --build "$OUT/build" -j 2; then
    BUILT=1
else
    cat "$OUT/configure.log"
    failed "CMake configure or build of tests/cpp"
fi

if [ "$BUILT" -eq 1 ]; then
    section "CTest: wrapper, no exceptions, ABI mismatch, OpenMesh adapter, cross-checks, valgrind, ASan"
    t0=$SECONDS
    if ! (cd "$OUT/build" && ctest --output-on-failure -j 2 --timeout 600); then
        failed "CTest (see the output above; logs in $OUT/build/Testing/Temporary/LastTest.log)"
    fi
    echo "(CTest: $((SECONDS - t0))s)"
    [ "$(cd "$OUT/build" && ctest -N | grep -c 'crosscheck_')" -gt 0 ] || failed "no cross-check test was configured"

    section "install; the README's C++ example through find_package and pkg-config"
    PREFIX="$OUT/prefix"
    CONSUMER="$OUT/consumer"
    rm -rf "$PREFIX" "$CONSUMER"
    mkdir -p "$CONSUMER"
    awk '/^```cpp$/{f=1;next} /^```$/{f=0} f' README.md >"$CONSUMER/example.cpp"
    cat >"$CONSUMER/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.16)
project(gcfseg_consumer CXX)
find_package(gcfseg 0.1 REQUIRED COMPONENTS openmesh)
add_executable(example example.cpp)
target_link_libraries(example PRIVATE gcfseg::openmesh)
message(STATUS "gcfseg ${gcfseg_VERSION}, ABI ${gcfseg_ABI_VERSION}")
EOF
    if [ ! -s "$CONSUMER/example.cpp" ]; then
        failed "no C++ example (a \`\`\`cpp block) in README.md"
    elif ! cmake --install "$OUT/build" --prefix "$PREFIX" >/dev/null; then
        failed "cmake --install"
    else
        find "$PREFIX" -type f | sed "s|$PREFIX/|  |" | sort
        if cmake -S "$CONSUMER" -B "$CONSUMER/build" -DCMAKE_PREFIX_PATH="$PREFIX" \
                -DCMAKE_BUILD_RPATH="$PREFIX/lib" >"$CONSUMER/configure.log" 2>&1 \
            && cmake --build "$CONSUMER/build" >"$CONSUMER/build.log" 2>&1; then
            grep 'gcfseg [0-9]' "$CONSUMER/configure.log" || true
            if (cd "$CONSUMER" && ./build/example "$ROOT/tests/data/bunny.off" 4 bunny_segments.ply \
                    | tee run.log) && grep -q '^4 segments' "$CONSUMER/run.log" \
                && head -c 400 "$CONSUMER/bunny_segments.ply" | grep -q 'property uchar red'; then
                echo "find_package(gcfseg COMPONENTS openmesh): built, ran, wrote a coloured PLY"
            else
                failed "the README's C++ example (find_package build) did not run as expected"
            fi
        else
            cat "$CONSUMER/configure.log" "$CONSUMER/build.log" 2>/dev/null | tail -n 30
            failed "the README's C++ example does not build with find_package(gcfseg COMPONENTS openmesh)"
        fi
        # A package that asks for a component that does not exist must fail to configure.
        mkdir -p "$CONSUMER/bad"
        printf 'cmake_minimum_required(VERSION 3.16)\nproject(bad CXX)\nfind_package(gcfseg REQUIRED COMPONENTS nosuch)\n' \
            >"$CONSUMER/bad/CMakeLists.txt"
        if cmake -S "$CONSUMER/bad" -B "$CONSUMER/bad/build" -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null 2>&1; then
            failed "find_package(gcfseg COMPONENTS nosuch) succeeded"
        else
            echo "find_package(gcfseg COMPONENTS nosuch): refused, as it should"
        fi
        export PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig"
        if flags=$(pkg-config --cflags --libs gcfseg-openmesh) \
            && g++ -std=c++17 -Wall -Wextra -Werror "$CONSUMER/example.cpp" -o "$CONSUMER/example_pc" \
                $flags -Wl,-rpath,"$PREFIX/lib" \
            && "$CONSUMER/example_pc" "$ROOT/tests/data/decimated-knight.off" 3 "$CONSUMER/knight.off" \
                | grep -q '^3 segments'; then
            echo "pkg-config gcfseg-openmesh ($flags): built and ran"
        else
            failed "the README's C++ example through pkg-config gcfseg-openmesh"
        fi
    fi
fi

section "the C++ example examples/cpp/openmesh_segment.cpp (g++, OpenMesh)"
rm -f "$OUT/openmesh_segment" "$OUT/openmesh_segment.ply"
if g++ -std=c++17 -Wall -Wextra -Werror -Iinclude examples/cpp/openmesh_segment.cpp \
        -o "$OUT/openmesh_segment" -L"$ROOT/target/release" -lgcfseg -lOpenMeshCore \
        -Wl,-rpath,"$ROOT/target/release" \
    && "$OUT/openmesh_segment" tests/data/decimated-knight.off "$OUT/openmesh_segment.ply" \
    && head -c 400 "$OUT/openmesh_segment.ply" | grep -q 'property uchar red'; then
    echo "examples/cpp/openmesh_segment.cpp: built, ran, wrote a coloured PLY"
else
    failed "examples/cpp/openmesh_segment.cpp does not build, run, or write a coloured PLY"
fi

finish
