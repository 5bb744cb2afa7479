#!/usr/bin/env bash
# Builds gcfseg's MeshLab plugin: libgcfseg.so (cargo), MeshLab 2020.09's source (for its
# headers, fetched once with `apt-get source meshlab`), then the plugin (CMake).
#
#   plugin/meshlab/build.sh              # prints the built plugin's path on its last line
#
# Environment:
#   GCFSEG_MESHLAB_SOURCE  unpacked MeshLab source; default: fetched into
#                          ${XDG_CACHE_HOME:-~/.cache}/gcfseg-meshlab (outside the repository)
#   GCFSEG_PLUGIN_BUILD    CMake build directory; default: <repo>/build/meshlab-plugin (git-ignored)
#   GCFSEG_BUILD_JOBS      compilers run at once; default: the number of cores
# Needs: cargo, cmake, a C++ compiler, qtbase5-dev libqt5opengl5-dev libglew-dev libeigen3-dev,
# dpkg-dev and a deb-src entry for apt-get source, and MeshLab 2020.09 installed (its
# libmeshlab-common.so is linked). tests/run_plugin_tests.sh installs all of it as root.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/gcfseg-meshlab"
BUILD="${GCFSEG_PLUGIN_BUILD:-$ROOT/build/meshlab-plugin}"

# The source must be the installed MeshLab's version: the plugin is compiled against its
# headers (CMeshO's layout, the plugin interface) and linked to the installed library.
meshlab_source() {
    if [ -n "${GCFSEG_MESHLAB_SOURCE:-}" ]; then
        echo "$GCFSEG_MESHLAB_SOURCE"
        return
    fi
    local found
    found=$(ls -d "$CACHE"/meshlab-2020.09*/ 2>/dev/null | head -n 1 || true)
    if [ -z "$found" ]; then
        mkdir -p "$CACHE"
        (cd "$CACHE" && apt-get source -qq meshlab >&2) ||
            { echo "apt-get source meshlab failed: is a deb-src entry configured (see README)?" >&2; exit 1; }
        found=$(ls -d "$CACHE"/meshlab-2020.09*/ | head -n 1)
    fi
    echo "${found%/}"
}

SOURCE=$(meshlab_source)
[ -f "$SOURCE/src/common/interfaces.h" ] || { echo "not a MeshLab source tree: $SOURCE" >&2; exit 1; }
echo "MeshLab source: $SOURCE" >&2

# Cargo rebuilds only what changed; the plugin links to the cdylib.
(cd "$ROOT" && cargo build --release -p gcfseg-capi --lib >&2)

cmake -S "$ROOT/plugin/meshlab" -B "$BUILD" -DMESHLAB_SOURCE_DIR="$SOURCE" \
    -DGCFSEG_LIBRARY="$ROOT/target/release/libgcfseg.so" >&2
cmake --build "$BUILD" -j "${GCFSEG_BUILD_JOBS:-$(nproc)}" >&2
echo "$BUILD/libfilter_gcfseg.so"
