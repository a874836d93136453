#!/usr/bin/env bash
# What a viewer costs the run: the stepping wall time that `grains run SCENE` reports (after its
# subscribers joined) alone, with grains-view beside it
# (--save), with a viewer that stops reading (SIGSTOP right after it subscribed: a slow viewer),
# and with a viewer killed mid-run. Interleaved repeats on the same machine; prints each time
# and the median ratio to the run alone.
#   viewer-config/scripts/viewer_cost.sh [SCENE] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/../.."
SCENE="${1:-cooling-md-eps0.7-small}"
REPS="${2:-3}"
BIN="${CARGO_TARGET_DIR:-$HOME/.cache/grains/target}/release"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

alone() { "$BIN/grains" run "$SCENE" --run-id "c-$1" >"$WORK/c-$1.out"; }
beside() {
  # mode: view | slow | killed
  local id="c-$1" mode="$2"
  "$BIN/grains-view" --run "$id" --save "$WORK/$id.rrd" >"$WORK/$id.view" 2>&1 &
  local v=$!
  "$BIN/grains" run "$SCENE" --run-id "$id" --wait-subscribers 1 >"$WORK/$id.out" &
  local r=$!
  # Stop or kill only once the viewer draws the run: an iceoryx2 subscriber connects to a
  # publisher from its own loop, so one frozen before that would never be counted.
  if [ "$mode" != view ]; then
    for _ in $(seq 300); do grep -q "drawing run" "$WORK/$id.view" && break; sleep 0.1; done
    sleep 1
    case "$mode" in
      slow) kill -STOP "$v" ;;
      killed) sleep 4; kill -KILL "$v" ;;
    esac
  fi
  wait "$r"
  kill -CONT "$v" 2>/dev/null || true
  kill "$v" 2>/dev/null || true
  wait "$v" 2>/dev/null || true
}

declare -A T
for i in $(seq "$REPS"); do
  for mode in alone view slow killed; do
    if [ "$mode" = alone ]; then alone "$mode$i"; else beside "$mode$i" "$mode"; fi
    T[$mode]+="$(sed -n 's/^wall \([0-9.]*\) s.*/\1/p' "$WORK/c-$mode$i.out") "
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
base=$(echo "${T[alone]}" | median)
echo "scene $SCENE, $REPS interleaved repeats, stepping wall seconds reported by grains run (median ratio to alone)"
for mode in alone view slow killed; do
  m=$(echo "${T[$mode]}" | median)
  printf "%-7s %s  median %.3f s  ratio %.3f\n" "$mode" "${T[$mode]}" "$m" "$(echo "$m / $base" | bc -l)"
done
