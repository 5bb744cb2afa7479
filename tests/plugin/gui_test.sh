#!/usr/bin/env bash
# The gcfseg filters through MeshLab's GUI under Xvfb, driven with xdotool:
#   tests/plugin/gui_test.sh PREFIX OUTDIR
# PREFIX: the user-owned MeshLab of install-user.sh; OUTDIR gets the screenshots (menu.png,
# dialog.png, segmented.png, error.png) and the GUI's logs.
#
# 1. bunny.off: Filters > Color Creation and Processing (screenshot: the gcfseg entries there),
#    "Fiedler Segmentation (gcfseg)" (screenshot: its dialog), k = 4, Apply, Close (screenshot:
#    the coloured bunny). MeshLab's log must say the filter ran with 4 segments.
# 2. decimated-knight.off, the same filter with k = -1: MeshLab must show its "Filter
#    Failure" dialog with gcfseg's message (screenshot) and keep running. (A k too large is no
#    failure: the most the mesh allows, with "gcfseg: warning: ..." in the log.)
#
# The clicks are at fixed positions: a 1280x1024 Xvfb screen without window manager, the
# MeshLab window resized to 1280x1000 at (0, 0), and the Filters menu of Debian's MeshLab
# 2020.09 with its own plugins (the entries are sorted, so gcfseg's place is fixed too). Each
# step is checked through MeshLab's log or the window list, not through the pictures. In the
# filter's dialog, whose height follows its description, the clicks are relative to its bottom.
set -euo pipefail
PREFIX="$1"
OUT="$2"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$OUT"

die() { printf 'gui_test.sh: FAILED: %s\n' "$*" >&2; exit 1; }

display=99
while [ -e "/tmp/.X11-unix/X$display" ] || [ -e "/tmp/.X$display-lock" ]; do display=$((display + 1)); done
Xvfb ":$display" -screen 0 1280x1024x24 -nolisten tcp >"$OUT/xvfb.log" 2>&1 &
XVFB=$!
MESHLAB=
cleanup() {
    [ -z "$MESHLAB" ] || kill "$MESHLAB" 2>/dev/null || true
    kill "$XVFB" 2>/dev/null || true
}
trap cleanup EXIT
export DISPLAY=":$display"
for _ in $(seq 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done
xdpyinfo >/dev/null 2>&1 || die "Xvfb did not start on $DISPLAY"

shot() { import -window root "$OUT/$1"; }
# Qt needs the pointer to move onto an entry before a click there counts.
click() { xdotool mousemove "$(($1 + 4))" "$(($2 + 4))"; sleep 0.3; xdotool mousemove "$1" "$2" click 1; sleep "${3:-1}"; }
wait_log() {  # wait_log LOG TEXT SECONDS
    for _ in $(seq $((10 * $3))); do grep -qF "$2" "$1" && return 0; sleep 0.1; done
    return 1
}

start_meshlab() {  # start_meshlab MESH LOG
    "$PREFIX/bin/meshlab" "$1" >"$2" 2>&1 &
    MESHLAB=$!
    wait_log "$2" "All files opened" 30 || die "MeshLab did not open $1: $(tail -5 "$2")"
    local window=
    for _ in $(seq 50); do
        window=$(xdotool search --name "MeshLab 2020.09" 2>/dev/null | head -1 || true)
        [ -n "$window" ] && break
        sleep 0.1
    done
    [ -n "$window" ] || die "no MeshLab window"
    sleep 2  # MeshLab sizes its window itself once it is shown; resize after that
    xdotool windowmove "$window" 0 0 windowsize "$window" 1280 1000
    sleep 1
}

open_fiedler_dialog() {
    click 120 10             # Filters
    click 222 211 1.5        # Color Creation and Processing
}

# The filter's dialog grows with its description above the parameters; the k field and the
# buttons keep their distance from its bottom edge.
dialog_bottom() {
    local id
    id=$(xdotool search --name "Fiedler Segmentation \(gcfseg\)" | head -n 1)
    [ -n "$id" ] || die "the filter's dialog did not open"
    eval "$(xdotool getwindowgeometry --shell "$id")"
    BOTTOM=$((Y + HEIGHT))
}

# ---- 1. segment the bunny through the dialog ----
LOG1="$OUT/gui-bunny.log"
start_meshlab "$ROOT/tests/data/bunny.off" "$LOG1"
open_fiedler_dialog
shot menu.png
click 483 362 2          # Fiedler Segmentation (gcfseg): its dialog
dialog_bottom
shot dialog.png
click 300 $((BOTTOM - 363)) 0.3   # the k field
xdotool key ctrl+a type 4
click 351 $((BOTTOM - 21)) 3      # Apply
wait_log "$LOG1" "gcfseg: Fiedler segmentation: 4 segments" 30 || die "the filter did not run: $(tail -5 "$LOG1")"
wait_log "$LOG1" "Applied filter Fiedler Segmentation (gcfseg)" 10 || die "MeshLab did not finish the filter"
click 121 $((BOTTOM - 21)) 2      # Close
shot segmented.png
grep -F "gcfseg:" "$LOG1" | sed 's/^/  bunny: /'
kill "$MESHLAB"; wait "$MESHLAB" 2>/dev/null || true; MESHLAB=

# ---- 2. a failing filter: MeshLab shows the error and goes on ----
LOG2="$OUT/gui-error.log"
start_meshlab "$ROOT/tests/data/decimated-knight.off" "$LOG2"
open_fiedler_dialog
click 483 362 2
dialog_bottom
click 300 $((BOTTOM - 363)) 0.3
xdotool key ctrl+a minus 1
click 351 $((BOTTOM - 21)) 3      # Apply
wait_log "$LOG2" "gcfseg: k must be at least 0, got -1" 30 || die "no gcfseg error in the log: $(tail -5 "$LOG2")"
xdotool search --name "Filter Failure" >/dev/null 2>&1 || die "MeshLab shows no Filter Failure dialog"
shot error.png
kill -0 "$MESHLAB" 2>/dev/null || die "MeshLab is gone after the failed filter"
xdotool key Return; sleep 1
kill -0 "$MESHLAB" 2>/dev/null || die "MeshLab is gone after the error dialog was closed"
grep -F "gcfseg:" "$LOG2" | sed 's/^/  knight: /'
echo "gui_test.sh: menu, dialog, apply, error dialog all as expected; screenshots in $OUT"
