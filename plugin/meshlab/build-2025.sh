#!/usr/bin/env bash
# Builds gcfseg's MeshLab plugin for MeshLab 2025.07's FilterPlugin interface, the one
# pymeshlab 2025.7 loads (pymeshlab.load_plugin):
#
#   plugin/meshlab/build-2025.sh        # prints the built plugin's path on its last line
#
# 1. MeshLab 2025.07's headers: Debian's source tarball of MeshLab 2025.07 (it carries vcglib),
#    downloaded once, checked against its SHA-256 and unpacked (src/common, src/vcglib/vcg,
#    src/vcglib/wrap only) into ${XDG_CACHE_HOME:-~/.cache}/gcfseg-meshlab, outside the
#    repository. MeshLab and vcglib are GPL-3.0, as is the plugin (LICENSE).
# 2. libgcfseg.so: cargo build --release -p gcfseg-capi --lib (incremental).
# 3. The plugin: g++ -std=c++17 against those headers, Debian's Qt 5 and Eigen headers, linked
#    to the libmeshlab-common.so and the Qt 5.15 libraries of the MeshLab it is loaded into
#    (default: the pymeshlab wheel's pymeshlab/lib). The binary must match that build: double
#    scalars (MESHLAB_SCALAR), the MeshLab version string (MESHLAB_VERSION; MeshLab refuses a
#    plugin of another version or precision), libstdc++'s new ABI (_GLIBCXX_USE_CXX11_ABI=1,
#    the default of g++ >= 5; the wheel's libmeshlab-common.so exports std::__cxx11 symbols,
#    built by GCC 11.4 on Ubuntu 22.04). Qt: Debian's 5.15.x headers, the wheel's 5.15.2
#    libraries; QPluginLoader requires the same major and minor version, not the same patch
#    release. libgcfseg.so is copied beside the plugin, found through RUNPATH $ORIGIN (or
#    $ORIGIN/.. when it lies one directory up, beside MeshLab's plugins directory).
#
# Environment:
#   GCFSEG_PYTHON          Python with pymeshlab, to find the wheel; default <repo>/.venv/bin/python
#   GCFSEG_MESHLAB_LIB     directory of libmeshlab-common.so and libQt5*.so.5 instead of the wheel's
#                          (one directory holding both, or symlinks to them)
#   GCFSEG_MESHLAB_SCALAR  double (pymeshlab, a double-precision MeshLab; default) or float (a MeshLab
#                          built with CMake's default, MESHLAB_BUILD_WITH_DOUBLE_SCALAR=OFF)
#   GCFSEG_PLUGIN_BUILD    build directory; default <repo>/build/meshlab2025-plugin (git-ignored)
#   GCFSEG_BUILD_JOBS      compilers run at once; default: the number of cores
# Needs: cargo, g++, curl, xz-utils, qtbase5-dev libglew-dev libeigen3-dev
# (tests/run_pymeshlab_plugin_tests.sh installs them as root).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
HERE="$ROOT/plugin/meshlab"
CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/gcfseg-meshlab"
BUILD="${GCFSEG_PLUGIN_BUILD:-$ROOT/build/meshlab2025-plugin}"
SCALAR="${GCFSEG_MESHLAB_SCALAR:-double}"
MESHLAB_VERSION=2025.07
TARBALL="meshlab_2025.07~dfsg.orig.tar.xz"
TARBALL_URL="http://deb.debian.org/debian/pool/main/m/meshlab/$TARBALL"
TARBALL_SHA256=d22c98d362f2a284e481af8dbfc272b2222f5b9c67b3cf8bec57d1c3161886f4
HEADERS="$CACHE/meshlab-2025.07-headers"

die() { echo "build-2025.sh: $*" >&2; exit 1; }

# Debian's tarball, verified, then only the header folders the plugin compiles against.
meshlab_headers() {
    [ -f "$HEADERS/src/common/plugins/interfaces/filter_plugin.h" ] && return
    mkdir -p "$CACHE"
    local tarball="$CACHE/$TARBALL"
    if [ ! -f "$tarball" ] || ! echo "$TARBALL_SHA256  $tarball" | sha256sum -c --quiet 2>/dev/null; then
        echo "downloading $TARBALL_URL" >&2
        curl -fsSL --retry 3 -o "$tarball.part" "$TARBALL_URL" || die "could not download $TARBALL_URL"
        mv "$tarball.part" "$tarball"
    fi
    echo "$TARBALL_SHA256  $tarball" | sha256sum -c --quiet || die "$tarball: SHA-256 mismatch"
    rm -rf "$HEADERS.part"
    mkdir -p "$HEADERS.part"
    tar -xJf "$tarball" -C "$HEADERS.part" --strip-components=1 --wildcards \
        '*/src/common/*' '*/src/vcglib/vcg/*' '*/src/vcglib/wrap/*'
    mv "$HEADERS.part" "$HEADERS"
}

# The MeshLab the plugin will be loaded into: its libmeshlab-common.so and Qt.
meshlab_lib() {
    if [ -n "${GCFSEG_MESHLAB_LIB:-}" ]; then
        echo "$GCFSEG_MESHLAB_LIB"
        return
    fi
    local python="${GCFSEG_PYTHON:-$ROOT/.venv/bin/python}"
    [ -x "$python" ] || die "$python not found: set GCFSEG_PYTHON to a Python with pymeshlab, or GCFSEG_MESHLAB_LIB"
    "$python" -c 'import os, pymeshlab; print(os.path.join(os.path.dirname(pymeshlab.__file__), "lib"))' \
        || die "pymeshlab does not import with $python"
}

meshlab_headers
LIB=$(meshlab_lib)
[ -f "$LIB/libmeshlab-common.so" ] || die "no libmeshlab-common.so in $LIB"
for header in /usr/include/x86_64-linux-gnu/qt5/QtWidgets/QAction /usr/include/eigen3/Eigen/Core /usr/include/GL/glew.h; do
    [ -e "$header" ] || die "$header missing: apt-get install qtbase5-dev libglew-dev libeigen3-dev"
done
echo "MeshLab $MESHLAB_VERSION headers: $HEADERS; libraries: $LIB; scalar: $SCALAR" >&2

(cd "$ROOT" && cargo build --release -p gcfseg-capi --lib >&2)

mkdir -p "$BUILD"
QT=/usr/include/x86_64-linux-gnu/qt5
DEFINES=(-DMESHLAB_SCALAR="$SCALAR" -DMESHLAB_VERSION="$MESHLAB_VERSION" -DGCFSEG_MESHLAB_API=2025
    -DQT_NO_DEBUG_OUTPUT)
INCLUDES=(-I"$HERE" -I"$HERE/meshlab2025" -I"$ROOT/include" -I"$HEADERS/src" -I"$HEADERS/src/vcglib"
    -I/usr/include/eigen3 -I"$QT" -I"$QT/QtCore" -I"$QT/QtGui" -I"$QT/QtWidgets" -I"$QT/QtXml" -I"$QT/QtOpenGL")
CXXFLAGS=(-std=c++17 -fPIC -O2 -D_GLIBCXX_USE_CXX11_ABI=1 -Wall -Wno-deprecated-declarations
    -Wno-deprecated-copy -Wno-class-memaccess -Wno-unknown-pragmas "${DEFINES[@]}" "${INCLUDES[@]}")
# moc needs the includes and defines too: MESHLAB_PLUGIN_IID_EXPORTER expands to the plugin's
# Q_PLUGIN_METADATA, which is what QPluginLoader looks for.
/usr/lib/qt5/bin/moc "${DEFINES[@]}" "${INCLUDES[@]}" "$HERE/meshlab2025/filter_gcfseg.h" \
    -o "$BUILD/moc_filter_gcfseg.cpp"

SOURCES=("$HERE/meshlab2025/filter_gcfseg.cpp" "$BUILD/moc_filter_gcfseg.cpp" "$HERE/gcfseg_filters.cpp"
    "$HERE/fiedler_filters.cpp" "$HERE/gcf_filters.cpp" "$HERE/gcfseg_handle.cpp" "$HERE/mesh_arrays.cpp"
    "$HERE/segment_output.cpp")
# One compiler per core; every build compiles all (a minute or two), no stale objects.
printf '%s\n' "${SOURCES[@]}" | xargs -P "${GCFSEG_BUILD_JOBS:-$(nproc)}" -I{} sh -c \
    'g++ "$@" -c "{}" -o "'"$BUILD"'/$(basename "{}" .cpp).o" || exit 255' _ "${CXXFLAGS[@]}" >&2

OBJECTS=()
for source in "${SOURCES[@]}"; do OBJECTS+=("$BUILD/$(basename "$source" .cpp).o"); done
cp -f "$ROOT/target/release/libgcfseg.so" "$BUILD/libgcfseg.so"
g++ -shared -o "$BUILD/libfilter_gcfseg.so" "${OBJECTS[@]}" -Wl,--no-undefined -Wl,--enable-new-dtags \
    -Wl,-rpath,'$ORIGIN:$ORIGIN/..' -Wl,-rpath-link,"$LIB" -L"$BUILD" -lgcfseg \
    "$LIB/libmeshlab-common.so" "$LIB/libQt5Widgets.so.5" "$LIB/libQt5Gui.so.5" "$LIB/libQt5Core.so.5" >&2
echo "$BUILD/libfilter_gcfseg.so"
