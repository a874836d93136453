#!/usr/bin/env bash
# Screenshot of the Rerun viewer on a recorded grains run, for the README.
#   viewer-config/scripts/screenshot.sh [SCENE] [OUT.png]
# Runs SCENE (default cooling-small) with the cooling, clusters and pairs analyzers and the
# recorder, logs the recorded MCAP with grains-view --from into an .rrd, and has the real Rerun
# viewer (rerun-sdk 0.36.3) render it under Xvfb with software Vulkan (mesa lavapipe) and save a
# screenshot. Needs: xvfb, mesa-vulkan-drivers, imagemagick (apt-get), rerun-sdk in $GRAINS_VENV.
set -euo pipefail
cd "$(dirname "$0")/../.."
SCENE="${1:-cooling-small}"
OUT="${2:-viewer-config/screenshots/$SCENE.png}"
BIN="${CARGO_TARGET_DIR:-$HOME/.cache/grains/target}/release"
VENV="${GRAINS_VENV:-$HOME/.cache/grains/venv}"
WORK="$(mktemp -d)"
trap 'kill "${XVFB:-0}" 2>/dev/null || true; rm -rf "$WORK"' EXIT

"$VENV/bin/rerun" analytics disable >/dev/null
RUN="shot-$$"
"$BIN/grains" run "$SCENE" --run-id "$RUN" --analyze cooling,clusters,pairs --record "$WORK" >/dev/null
"$BIN/grains-view" --from "$WORK/$RUN/run.mcap" --save "$WORK/run.rrd"

Xvfb :77 -screen 0 1600x900x24 >/dev/null 2>&1 &
XVFB=$!
sleep 1
# A fresh viewer state, so the layout is the blueprint sent with the recording.
export XDG_DATA_HOME="$WORK/xdg"
# The viewer saves the screenshot and quits (its exit status after saving is not reliable, so
# the file is what counts); its gRPC server listens on loopback only.
DISPLAY=:77 WGPU_BACKEND=vulkan timeout 300 "$VENV/bin/rerun" "$WORK/run.rrd" --bind 127.0.0.1 \
  --window-size 1600x900 --screenshot-to "$WORK/shot.png" >"$WORK/rerun.log" 2>&1 || true
[ -s "$WORK/shot.png" ] || { tail -20 "$WORK/rerun.log"; exit 1; }
mkdir -p "$(dirname "$OUT")"
convert "$WORK/shot.png" -resize 1600x900 "$OUT"
echo "wrote $OUT"
