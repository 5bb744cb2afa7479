#!/usr/bin/env bash
# The MeshLab 2025.07 plugin's tests, through pymeshlab (plugin/meshlab/meshlab2025,
# tests/plugin/test_pymeshlab_plugin.py):
#   bash tests/run_pymeshlab_plugin_tests.sh [extra pytest arguments]
#
# 1. Installs what it needs when missing (as root, apt-get): g++, the Qt 5 and Eigen headers
#    (qtbase5-dev libglew-dev libeigen3-dev), curl and xz-utils; the .venv that
#    tests/run_python_tests.sh makes (created here with numpy, pytest and pymeshlab from PyPI
#    when missing).
# 2. Builds the plugin with plugin/meshlab/build-2025.sh: libgcfseg (cargo, incremental),
#    MeshLab 2025.07's headers from Debian's checksummed source tarball (downloaded once into
#    ~/.cache/gcfseg-meshlab), linked to the .venv's pymeshlab wheel (its libmeshlab-common.so
#    and Qt 5.15), libgcfseg.so copied beside it.
# 3. pytest tests/plugin/test_pymeshlab_plugin.py: pymeshlab.load_plugin, every filter on meshes
#    pymeshlab loaded, quality equal to the C API's labels (the binding from bindings/python/src
#    on the libgcfseg.so beside the plugin), bad parameters and hostile meshes as
#    PyMeshLabException with gcfseg's message, the filters in pymeshlab's lists.
# 4. A clean venv with nothing but pymeshlab (build/pymeshlab-clean-venv): load_plugin and a
#    segmentation, as a pymeshlab user would.
# Exits non-zero when anything fails.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
START=$SECONDS
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
CLEAN_VENV="$ROOT/build/pymeshlab-clean-venv"
export PIP_DISABLE_PIP_VERSION_CHECK=1

section() { printf '\n==== %s ====\n' "$*"; }
die() { printf 'run_pymeshlab_plugin_tests.sh: FAILED: %s\n' "$*" >&2; exit 1; }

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
    apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}

# pymeshlab's wheel needs a few system libraries (OpenGL, X11, fontconfig).
pymeshlab_imports() {
    local python="$1"
    if ! err=$("$python" -c "import pymeshlab" 2>&1); then
        echo "pymeshlab does not import yet: $(tail -1 <<<"$err")"
        apt_install libgl1 libopengl0 libglx0 libglu1-mesa libegl1 libx11-6 libxext6 libxrender1 \
            libxcb1 libxkbcommon0 libsm6 libice6 libdbus-1-3 libfontconfig1 libfreetype6 libgomp1
        "$python" -c "import pymeshlab" || die "pymeshlab does not import with $python"
    fi
}

section "packages"
needed=()
for package in g++ qtbase5-dev libglew-dev libeigen3-dev curl xz-utils ca-certificates python3-venv; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
        || needed+=("$package")
done
[ ${#needed[@]} -eq 0 ] || apt_install "${needed[@]}"
if ! command -v cargo >/dev/null; then
    [ -x "$HOME/.cargo/bin/cargo" ] && export PATH="$HOME/.cargo/bin:$PATH" || die "cargo not found"
fi
echo "$(g++ --version | head -1) | $(cargo --version) | Qt headers $(dpkg-query -W -f='${Version}' qtbase5-dev)"

section "Python: .venv with numpy, pytest and pymeshlab"
[ -x "$PY" ] || python3 -m venv "$VENV"
"$PY" -c "import numpy, pytest, pymeshlab" >/dev/null 2>&1 || "$PY" -m pip install -q numpy pytest pymeshlab
pymeshlab_imports "$PY"
"$PY" -c "from importlib.metadata import version as v; print(*(f'{p} {v(p)}' for p in ('pymeshlab', 'numpy', 'pytest')), sep=' | ')"

section "build: plugin/meshlab/build-2025.sh against the .venv's pymeshlab"
build_start=$SECONDS
PLUGIN=$(GCFSEG_PYTHON="$PY" bash plugin/meshlab/build-2025.sh | tail -n 1)
LIBRARY="$(dirname "$PLUGIN")/libgcfseg.so"
[ -f "$PLUGIN" ] && [ -f "$LIBRARY" ] || die "build-2025.sh left no $PLUGIN and $LIBRARY"
cmp -s "$LIBRARY" "$ROOT/target/release/libgcfseg.so" || die "$LIBRARY is not the freshly built target/release/libgcfseg.so"
readelf -d "$PLUGIN" | grep -q 'RUNPATH.*\$ORIGIN' || die "$PLUGIN has no RUNPATH \$ORIGIN (libgcfseg.so beside it)"
echo "built in $((SECONDS - build_start)) s: $PLUGIN"

section "pytest tests/plugin/test_pymeshlab_plugin.py"
set +e
GCFSEG_PYMESHLAB_PLUGIN="$PLUGIN" GCFSEG_LIBRARY="$LIBRARY" \
    PYTHONPATH="$ROOT/bindings/python/src${PYTHONPATH:+:$PYTHONPATH}" \
    "$PY" -m pytest -q -p no:cacheprovider tests/plugin/test_pymeshlab_plugin.py "$@"
rc=$?
set -e
[ "$rc" -ne 5 ] || die "pytest collected no test"
[ "$rc" -eq 0 ] || die "pytest exited with $rc (after $((SECONDS - START)) s)"

section "the Python blocks of docs/meshlab.md, as written"
DOCS="$ROOT/build/python/meshlab-docs"
mkdir -p "$DOCS" && ln -sfn "$ROOT/tests" "$DOCS/tests" && ln -sfn "$ROOT/build" "$DOCS/build"
awk '/^```python$/{f=1;next} /^```$/{f=0} f' docs/meshlab.md >"$DOCS/snippet.py"
[ -s "$DOCS/snippet.py" ] || die "no \`\`\`python block in docs/meshlab.md"
[ "$PLUGIN" -ef "$ROOT/build/meshlab2025-plugin/libfilter_gcfseg.so" ] \
    || die "docs/meshlab.md loads build/meshlab2025-plugin/libfilter_gcfseg.so, the plugin is $PLUGIN"
(cd "$DOCS" && "$PY" snippet.py) || die "the Python blocks of docs/meshlab.md"

section "a clean venv with pymeshlab only: load_plugin and segment"
[ -x "$CLEAN_VENV/bin/python" ] || python3 -m venv "$CLEAN_VENV"
"$CLEAN_VENV/bin/python" -c "import pymeshlab" >/dev/null 2>&1 || "$CLEAN_VENV/bin/python" -m pip install -q pymeshlab
pymeshlab_imports "$CLEAN_VENV/bin/python"
(cd "$CLEAN_VENV" && env -u PYTHONPATH -u GCFSEG_LIBRARY -u LD_LIBRARY_PATH bin/python -c "
import sys, numpy, pymeshlab
pymeshlab.load_plugin(sys.argv[1])
ms = pymeshlab.MeshSet()
ms.load_new_mesh(sys.argv[2])
ms.apply_filter('compute_segmentation_fiedler', k=4, weights='cotangent')
labels = ms.current_mesh().face_scalar_array()
assert sorted(set(labels)) == [0, 1, 2, 3], sorted(set(labels))
try:
    import gcfseg
    sys.exit('gcfseg is importable in the clean venv')
except ImportError:
    pass
print('clean venv: 4 segments on', sys.argv[2], '| faces per segment', numpy.bincount(labels.astype(int)))
" "$PLUGIN" "$ROOT/tests/data/bunny.off") || die "the plugin does not segment in a clean venv"

echo "run_pymeshlab_plugin_tests.sh: all pymeshlab plugin tests passed in $((SECONDS - START)) s"
