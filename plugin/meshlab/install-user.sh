#!/usr/bin/env bash
# A user-owned MeshLab with gcfseg's plugin, no root needed (besides the packages build.sh needs).
#
#   plugin/meshlab/install-user.sh [PREFIX]     # default PREFIX: ~/.local/opt/meshlab-gcfseg
#   PREFIX/bin/meshlab mesh.ply                 # the GUI with gcfseg's filters
#   PREFIX/bin/meshlabserver -i in.ply -o out.ply -m vq fq vc fc -s script.mlx
#
# MeshLab 2020.09 looks for its plugins relative to its own binary
# (../lib/x86_64-linux-gnu/meshlab/plugins), so PREFIX gets copies of the two binaries,
# symlinks to the system's libmeshlab-common.so, plugins and shaders, and the gcfseg plugin with
# libgcfseg.so beside them. Nothing under /usr is written. Rerun it after rebuilding gcfseg.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PREFIX="${1:-$HOME/.local/opt/meshlab-gcfseg}"
SYSTEM_LIB=/usr/lib/x86_64-linux-gnu/meshlab
LIB="$PREFIX/lib/x86_64-linux-gnu/meshlab"

for binary in /usr/bin/meshlab /usr/bin/meshlabserver "$SYSTEM_LIB/libmeshlab-common.so"; do
    [ -e "$binary" ] || { echo "$binary not found: install MeshLab 2020.09 (apt-get install meshlab)" >&2; exit 1; }
done

PLUGIN=$("$HERE/build.sh" | tail -n 1)

mkdir -p "$PREFIX/bin" "$LIB/plugins" "$PREFIX/share"
# Copies, not symlinks: MeshLab finds its directory through /proc/self/exe, which resolves them.
cp -f /usr/bin/meshlab /usr/bin/meshlabserver "$PREFIX/bin/"
ln -sfn "$SYSTEM_LIB/libmeshlab-common.so" "$LIB/libmeshlab-common.so"
ln -sfn /usr/share/meshlab "$PREFIX/share/meshlab"
for plugin in "$SYSTEM_LIB"/plugins/*.so; do
    ln -sfn "$plugin" "$LIB/plugins/$(basename "$plugin")"
done
# The plugin and libgcfseg.so (beside libmeshlab-common.so, found through the plugin's RUNPATH).
cmake --install "$(dirname "$PLUGIN")" --prefix "$PREFIX" >/dev/null
echo "installed: $LIB/plugins/libfilter_gcfseg.so"
echo "run: $PREFIX/bin/meshlab   (and $PREFIX/bin/meshlabserver)"
