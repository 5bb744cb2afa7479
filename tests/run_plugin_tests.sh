#!/usr/bin/env bash
# The MeshLab plugin's tests (plugin/meshlab, tests/plugin):
#   bash tests/run_plugin_tests.sh
#
# 1. Installs what it needs when missing (as root, apt-get): MeshLab 2020.09 (meshlab, with
#    meshlabserver), the build dependencies (qtbase5-dev libqt5opengl5-dev libglew-dev
#    libeigen3-dev cmake g++ make dpkg-dev), Xvfb (xvfb xauth), a deb-src entry for the system's
#    Debian release when none is configured, and a Python venv (.venv, shared with
#    tests/run_python_tests.sh) with numpy and pymeshlab.
# 2. Builds libgcfseg (cargo build --release -p gcfseg-capi --lib, incremental), fetches MeshLab's source once
#    (apt-get source meshlab, into ~/.cache/gcfseg-meshlab) and builds the plugin against it
#    (plugin/meshlab/build.sh), then lays out a user-owned MeshLab in build/meshlab-user with
#    plugin/meshlab/install-user.sh (nothing under /usr is written).
# 3. Checks that meshlabserver loads the plugin and lists its filters with their parameters.
# 4. Runs tests/plugin/check_meshlabserver.py under one xvfb-run: .mlx scripts of every filter on
#    real meshes through that meshlabserver, the written PLY read back with pymeshlab, its
#    quality compared with what the C API (the Python binding from bindings/python/src, on the
#    very libgcfseg.so installed beside the plugin) gives for the same arrays and parameters;
#    bad meshes and bad parameters must end in a filter error, never a crash.
# 5. Drives MeshLab's GUI under Xvfb (tests/plugin/gui_test.sh): the Filters menu, the filter's
#    dialog, Apply on the bunny, a failing filter that must show MeshLab's error dialog and leave
#    MeshLab running; screenshots in build/plugin-tests/gui (GCFSEG_UPDATE_SCREENSHOTS=1 copies
#    them to docs/meshlab/, which the README shows).
# Exits non-zero when anything fails.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
START=$SECONDS
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
PREFIX="$ROOT/build/meshlab-user"
WORK="$ROOT/build/plugin-tests"
export PIP_DISABLE_PIP_VERSION_CHECK=1

section() { printf '\n==== %s ====\n' "$*"; }
die() { printf 'run_plugin_tests.sh: FAILED: %s\n' "$*" >&2; exit 1; }

APT_UPDATED=0
apt_update() {
    if [ "$APT_UPDATED" -eq 0 ]; then
        apt-get update -qq
        APT_UPDATED=1
    fi
}
apt_install() {
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
        die "needs the Debian package(s) $* (run as root, or install them: apt-get install $*)"
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt_update
    echo "apt-get install $*"
    apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}

section "packages"
needed=()
for package in meshlab qtbase5-dev libqt5opengl5-dev libglew-dev libeigen3-dev cmake g++ make \
        dpkg-dev xvfb xauth python3-venv xdotool imagemagick x11-utils; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
        || needed+=("$package")
done
[ ${#needed[@]} -eq 0 ] || apt_install "${needed[@]}"
if ! command -v cargo >/dev/null; then
    [ -x "$HOME/.cargo/bin/cargo" ] && export PATH="$HOME/.cargo/bin:$PATH" || die "cargo not found"
fi
meshlab_version=$(dpkg-query -W -f='${Version}' meshlab)
echo "meshlab $meshlab_version | $(cmake --version | head -1) | $(g++ --version | head -1) | $(cargo --version)"
case "$meshlab_version" in
    2020.09*) ;;
    *) die "the plugin targets MeshLab 2020.09; this system has meshlab $meshlab_version" ;;
esac

section "MeshLab source (apt-get source meshlab, once)"
CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/gcfseg-meshlab"
if ! ls -d "$CACHE"/meshlab-2020.09*/src/common >/dev/null 2>&1 && [ -z "${GCFSEG_MESHLAB_SOURCE:-}" ]; then
    if ! apt-get source --print-uris -qq meshlab >/dev/null 2>&1; then
        # No deb-src entry: add one for this Debian release (the same mirror as its deb entry).
        [ "$(id -u)" -eq 0 ] || die "apt-get source needs a deb-src entry for meshlab (see README)"
        . /etc/os-release
        echo "adding /etc/apt/sources.list.d/gcfseg-deb-src.sources (deb-src for $VERSION_CODENAME)"
        cat > /etc/apt/sources.list.d/gcfseg-deb-src.sources <<EOF
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $VERSION_CODENAME $VERSION_CODENAME-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
        APT_UPDATED=0
        apt_update
    fi
fi
# build.sh fetches it into $CACHE when it is not there yet.

section "build: libgcfseg, the plugin, a user-owned MeshLab in build/meshlab-user"
build_start=$SECONDS
bash plugin/meshlab/install-user.sh "$PREFIX"
SERVER="$PREFIX/bin/meshlabserver"
LIBRARY="$PREFIX/lib/x86_64-linux-gnu/meshlab/libgcfseg.so"
PLUGIN="$PREFIX/lib/x86_64-linux-gnu/meshlab/plugins/libfilter_gcfseg.so"
[ -x "$SERVER" ] && [ -f "$LIBRARY" ] && [ -f "$PLUGIN" ] || die "install-user.sh left no $SERVER, $LIBRARY and $PLUGIN"
cmp -s "$LIBRARY" "$ROOT/target/release/libgcfseg.so" || die "$LIBRARY is not the freshly built target/release/libgcfseg.so"
# The plugin finds libgcfseg.so beside libmeshlab-common.so through its RUNPATH, not through
# LD_LIBRARY_PATH or the system's library path.
resolved=$(env -u LD_LIBRARY_PATH ldd "$PLUGIN" | awk '/libgcfseg.so/ {print $3}')
[ "$(readlink -f "$resolved")" = "$(readlink -f "$LIBRARY")" ] || die "the plugin resolves libgcfseg.so to '$resolved', not $LIBRARY"
echo "built and installed in $((SECONDS - build_start)) s; plugin -> $resolved"

section "Python: .venv with numpy and pymeshlab (the reference loader)"
if [ ! -x "$PY" ]; then
    python3 -m venv "$VENV"
fi
if ! "$PY" -c "import numpy, pymeshlab" >/dev/null 2>&1; then
    "$PY" -m pip install -q numpy pymeshlab
fi
# pymeshlab's wheel needs a few OpenGL/X11 libraries; MeshLab's packages bring most of them.
if ! err=$("$PY" -c "import pymeshlab" 2>&1); then
    echo "pymeshlab does not import yet: $(tail -1 <<<"$err")"
    apt_install libgl1 libopengl0 libglx0 libglu1-mesa libegl1 libx11-6 libxext6 libxrender1 \
        libxcb1 libxkbcommon0 libsm6 libice6 libdbus-1-3 libfontconfig1 libfreetype6 libgomp1
    "$PY" -c "import pymeshlab" || die "pymeshlab does not import"
fi
# The reference: the binding's Python sources on the library installed beside the plugin.
export PYTHONPATH="$ROOT/bindings/python/src${PYTHONPATH:+:$PYTHONPATH}"
export GCFSEG_LIBRARY="$LIBRARY"
"$PY" -c "import gcfseg, pymeshlab, numpy; print('gcfseg', gcfseg.__version__, 'from', gcfseg.library_path, '| numpy', numpy.__version__)"; "$PY" -c "from importlib.metadata import version; print('pymeshlab', version('pymeshlab'))"

rm -rf "$WORK"
mkdir -p "$WORK"

section "meshlabserver loads the plugin"
# -d writes MeshLab's list of every filter with its parameters.
xvfb-run -a "$SERVER" -d "$WORK/filters.txt" >"$WORK/dump.log" 2>&1 || true
for filter in "Fiedler Segmentation (gcfseg)" "Refine Selected Segment (gcfseg Fiedler)" \
        "Fiedler Vector to Vertex Quality (gcfseg)" "GCF Segmentation (gcfseg)" \
        "GCF Distance from Vertex to Vertex Quality (gcfseg)"; do
    grep -qF "$filter" "$WORK/filters.txt" 2>/dev/null || { cat "$WORK/dump.log"; die "meshlabserver does not list \"$filter\""; }
    echo "listed: $filter"
done

section "meshlabserver runs .mlx scripts on real meshes, results against the C API"
checks_start=$SECONDS
set +e
xvfb-run -a -s "-screen 0 1280x1024x24" "$PY" tests/plugin/check_meshlabserver.py "$SERVER" "$WORK"
rc=$?
set -e
[ "$rc" -eq 0 ] || die "check_meshlabserver.py exited $rc (logs and scripts in $WORK; after $((SECONDS - START)) s)"
echo "meshlabserver checks in $((SECONDS - checks_start)) s"

section "MeshLab GUI under Xvfb: Filters menu, the filter's dialog, Apply, an error dialog"
gui_start=$SECONDS
bash tests/plugin/gui_test.sh "$PREFIX" "$WORK/gui" || die "the GUI test failed (screenshots and logs in $WORK/gui)"
echo "GUI test in $((SECONDS - gui_start)) s"
if [ "${GCFSEG_UPDATE_SCREENSHOTS:-0}" = 1 ]; then
    mkdir -p docs/meshlab
    cp "$WORK"/gui/{menu,dialog,segmented,error}.png docs/meshlab/
    echo "screenshots copied to docs/meshlab/"
fi
echo "run_plugin_tests.sh: all plugin tests passed in $((SECONDS - START)) s"
