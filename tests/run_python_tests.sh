#!/usr/bin/env bash
# The Python binding's tests (bindings/python, tests/python):
#   bash tests/run_python_tests.sh [extra pytest arguments]
#
# Creates .venv at the repository root when missing (python3 -m venv .venv), installs the test
# dependencies from PyPI (numpy, pytest, pymeshlab, tqdm, matplotlib, trimesh, scipy,
# dask[distributed]), installs the
# binding with `pip install ./bindings/python` (which builds libgcfseg with cargo and bundles
# it), then runs pytest on tests/python. Works on a fresh Debian machine as root: a missing
# C compiler, python3-venv, or a system library that pymeshlab's wheel needs is installed with
# apt-get. Then runs examples/python/*.py and the Python blocks of README.md and docs/*.md. Exits non-zero when
# any test or example fails or when no test ran (pytest's exit code 5).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
START=$SECONDS
export PIP_DISABLE_PIP_VERSION_CHECK=1
export MPLBACKEND=Agg

section() { printf '\n==== %s ====\n' "$*"; }
die() { printf 'run_python_tests.sh: FAILED: %s\n' "$*" >&2; exit 1; }

APT_UPDATED=0
apt_install() {
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
        die "needs the Debian package(s) $* (run as root, or install them: apt-get install $*)"
    fi
    export DEBIAN_FRONTEND=noninteractive
    if [ "$APT_UPDATED" -eq 0 ]; then
        apt-get update -qq
        APT_UPDATED=1
    fi
    echo "apt-get install $*"
    apt-get install -y -qq "$@" >/dev/null
}

section "tools"
command -v python3 >/dev/null || apt_install python3 python3-venv
command -v cc >/dev/null || apt_install build-essential
if ! command -v cargo >/dev/null; then
    [ -x "$HOME/.cargo/bin/cargo" ] && export PATH="$HOME/.cargo/bin:$PATH" \
        || die "cargo not found: pip install ./bindings/python builds libgcfseg with it"
fi
python3 --version
cc --version | head -1
cargo --version

section "virtual environment ($VENV)"
if [ ! -x "$PY" ]; then
    if ! python3 -m venv "$VENV"; then
        rm -rf "$VENV"
        apt_install python3-venv
        python3 -m venv "$VENV"
    fi
fi
"$PY" --version
"$PY" -m pip install -q numpy pytest pymeshlab tqdm matplotlib trimesh scipy "dask[distributed]"  # scipy: trimesh's graph engine; dask: examples/python/segment_dask.py

# pymeshlab's wheel needs a few system libraries (OpenGL, X11, fontconfig...). When its import
# fails for a missing .so, install the Debian package that holds it and try again.
debian_package_of() {
    case "$1" in
        libGL.so*) echo libgl1 ;;
        libOpenGL.so*) echo libopengl0 ;;
        libGLX.so*) echo libglx0 ;;
        libGLdispatch.so*) echo libglvnd0 ;;
        libGLU.so*) echo libglu1-mesa ;;
        libEGL.so*) echo libegl1 ;;
        libX11.so*) echo libx11-6 ;;
        libXext.so*) echo libxext6 ;;
        libXrender.so*) echo libxrender1 ;;
        libxcb.so*) echo libxcb1 ;;
        libxkbcommon.so*) echo libxkbcommon0 ;;
        libSM.so*) echo libsm6 ;;
        libICE.so*) echo libice6 ;;
        libdbus-1.so*) echo libdbus-1-3 ;;
        libfontconfig.so*) echo libfontconfig1 ;;
        libfreetype.so*) echo libfreetype6 ;;
        libpng16.so*) echo libpng16-16 ;;
        libgomp.so*) echo libgomp1 ;;
        libgmp.so*) echo libgmp10 ;;
        libbsd.so*) echo libbsd0 ;;
        libbrotli*) echo libbrotli1 ;;
        libexpat.so*) echo libexpat1 ;;
        libz.so*) echo zlib1g ;;
        *) echo "libgl1 libopengl0 libglx0 libglu1-mesa libegl1 libx11-6 libxext6 libxrender1 libxcb1 libxkbcommon0 libsm6 libice6 libdbus-1-3 libfontconfig1 libfreetype6 libgomp1" ;;
    esac
}
for attempt in 1 2 3 4 5 6; do
    if err=$("$PY" -c "import pymeshlab" 2>&1); then
        break
    fi
    missing=$(grep -o '[^ :/]*\.so[.0-9]*: cannot open shared object file' <<<"$err" \
        | head -1 | cut -d: -f1 || true)
    [ "$attempt" -lt 6 ] || die "pymeshlab does not import: $err"
    echo "pymeshlab needs ${missing:-a system library}: $(tail -1 <<<"$err")"
    # shellcheck disable=SC2046
    apt_install $(debian_package_of "$missing")
done
"$PY" -c "from importlib.metadata import version as v; print(*(f'{p} {v(p)}' for p in ('numpy', 'pymeshlab', 'pytest', 'matplotlib', 'trimesh', 'tqdm', 'distributed')), sep=' | ')"

section "pip install ./bindings/python (builds libgcfseg with cargo)"
"$PY" -m pip install -q --no-deps --force-reinstall ./bindings/python
"$PY" -c "import gcfseg; print('gcfseg', gcfseg.__version__, 'from', gcfseg.library_path)"

section "pytest tests/python"
set +e
(cd "$ROOT" && "$PY" -m pytest -q -p no:cacheprovider tests/python "$@")
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    die "pytest collected no test"
elif [ "$rc" -ne 0 ]; then
    die "pytest exited with $rc (after $((SECONDS - START)) s)"
fi

# The examples a user copies and the README's Python snippet, run as written from the root
# (not when pytest only collects: tests/run_cpp_tests.sh sets .venv up that way).
case " $* " in
*" --collect-only "*) ;;
*)
    section "examples/python, the Python blocks of README.md and docs/"
    OUT="$ROOT/build/python"
    mkdir -p "$OUT"
    "$PY" examples/python/segment_numpy.py tests/data/decimated-knight.off "$OUT/segment_numpy.labels" \
        || die "examples/python/segment_numpy.py"
    [ "$(wc -l <"$OUT/segment_numpy.labels")" -eq 1000 ] || die "segment_numpy.py: no 1000 labels"
    "$PY" examples/python/segment_pymeshlab.py tests/data/decimated-knight.off "$OUT/segment_pymeshlab.ply" \
        || die "examples/python/segment_pymeshlab.py"
    # A local Dask cluster of two worker processes; --verify: the labels of a single-process run.
    "$PY" examples/python/segment_dask.py tests/data/decimated-knight.off tests/data/camelhead.off \
        tests/data/hourglass_ico.obj --workers 2 --out "$OUT/dask" --verify \
        || die "examples/python/segment_dask.py"
    [ "$(wc -l <"$OUT/dask/decimated-knight.labels")" -eq 1000 ] || die "segment_dask.py: no 1000 labels"
    awk '/^```python$/{f=1;next} /^```$/{f=0} f' README.md >"$OUT/readme_snippet.py"
    [ -s "$OUT/readme_snippet.py" ] || die "no \`\`\`python block in README.md"
    "$PY" "$OUT/readme_snippet.py" || die "the README's Python snippet"
    # Every Python block of docs/, in a folder of its own (they write files) that sees tests/.
    mkdir -p "$OUT/docs" && ln -sfn "$ROOT/tests" "$OUT/docs/tests"
    for doc in docs/*.md; do
        # meshlab.md's blocks load the built pymeshlab plugin: run_pymeshlab_plugin_tests.sh.
        [ "$doc" != docs/meshlab.md ] || continue
        awk '/^```python$/{f=1;next} /^```$/{f=0} f' "$doc" >"$OUT/docs/snippet.py"
        [ -s "$OUT/docs/snippet.py" ] || continue
        echo "$doc: its Python blocks"
        (cd "$OUT/docs" && MPLBACKEND=Agg "$PY" snippet.py) || die "the Python blocks of $doc"
    done
    ;;
esac
echo "run_python_tests.sh: all Python tests passed in $((SECONDS - START)) s"
