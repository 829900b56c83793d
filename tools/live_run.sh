#!/usr/bin/env bash
# The whole system live, each part its own process over DDS (shared memory): simulated
# cameras (`astrodeck simulate --publish`), two sensor services and fusion, every phase
# recorded by `astrodeck record` (all topics but the raw images). Used by tools/demo.sh and
# tools/results.sh.
#
#   tools/live_run.sh BUILD_DIR OUT_DIR DOCK_SCENARIO SEA_SCENARIO SEA_ENVIRONMENT SEA_FRAMES [FUSION_CONFIG]
#
# FUSION_CONFIG: the fusion service's file, default config/fusion.yaml (config/fusion-real.yaml
# tells fusion the heads' motion in their mounts, for the paper-noise scenarios).
#
# 1. dock calibration: both sensor services calibrate from 100 solved frames of the dock night
#    (OUT_DIR/calibration-a1.yaml, -a2.yaml; OUT_DIR/dock-calibration.mcap);
# 2. the dock check: the same night again, measured with the new calibrations and fused
#    (OUT_DIR/dock-check.mcap);
# 3. at sea: SEA_FRAMES frames per head measured and fused (OUT_DIR/at-sea.mcap), the sensors
#    given SEA_ENVIRONMENT (that night's site, weather and Earth orientation).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="$1"
live="$2"
dock_scenario="$3"
sea_scenario="$4"
sea_environment="$5"
sea_frames="$6"
fusion_config="${7:-config/fusion.yaml}"
astrodeck="$build/services/cli/astrodeck"
# Shared memory on domain 42. Every phase runs under `astrodeck record` (all topics but the
# raw images, which would be 40 MB/s); the recordings replay with `astrodeck replay`.
sensor="$build/services/sensor/astrodeck-sensor"
fusion="$build/services/fusion/astrodeck-fusion"
rm -rf "$live"
mkdir -p "$live"
dds=(--domain 42 --dds-profile astrodeck_participant_local)
pids=()
cleanup_live() { [ ${#pids[@]} -eq 0 ] || kill -KILL "${pids[@]}" 2>/dev/null || true; }
trap cleanup_live EXIT
start_services() {  # phase, sensor mode, environment file (site, weather and Earth orientation of the night)
  for s in 1 2; do
    "$sensor" --config "config/sensors/a$s.yaml" --environment "$3" --mode "$2" \
      --calibration-frames 100 --calibration-file "$live/calibration-a$s.yaml" "${dds[@]}" \
      2>"$live/$1-sensor-a$s.log" &
    pids+=("$!")
  done
  "$fusion" --config "$fusion_config" "${dds[@]}" 2>"$live/$1-fusion.log" &
  pids+=("$!")
  "$astrodeck" record --out "$live/$1.mcap" --no-images "${dds[@]}" >"$live/$1-record.log" 2>&1 &
  recorder=$!
}
stop_services() {  # phase
  kill -INT "$recorder"
  wait "$recorder" || true
  kill -TERM "${pids[@]}" 2>/dev/null || true
  wait "${pids[@]}" 2>/dev/null || true
  pids=()
  head -1 "$live/$1-record.log"
}
wait_for_files() {  # seconds, files...
  local limit=$1
  shift
  for _ in $(seq $((limit * 10))); do
    local all=1
    for f in "$@"; do [ -f "$f" ] || all=0; done
    [ $all = 1 ] && return 0
    sleep 0.1
  done
  echo "timed out waiting for $*" >&2
  return 1
}

echo "-- 1. dock calibration: both sensor services calibrate from 100 solved frames of $dock_scenario"
start_services dock-calibration calibrate config/site.yaml
"$astrodeck" simulate "$dock_scenario" --publish --rate 1 "${dds[@]}" --wait-for-readers 2
wait_for_files 60 "$live/calibration-a1.yaml" "$live/calibration-a2.yaml"
stop_services dock-calibration
grep -h "calibration saved" "$live/dock-calibration-sensor-a1.log" "$live/dock-calibration-sensor-a2.log"

echo "-- 2. the ship attitude checked in dock: the same night measured with the new calibrations, fused"
start_services dock-check measure config/site.yaml
"$astrodeck" simulate "$dock_scenario" --publish --rate 2 --frames 80 "${dds[@]}" --wait-for-readers 2
sleep 1   # the last epoch's fused attitude reaches the recorder
stop_services dock-check

echo "-- 3. at sea: the ship rolling, A2 exposing 50 ms after A1, the INS rates; both heads fused"
start_services at-sea measure "$sea_environment"
"$astrodeck" simulate "$sea_scenario" --publish --prerender --rate 1 --frames "$sea_frames" "${dds[@]}" \
  --wait-for-readers 2
sleep 1
stop_services at-sea
"$astrodeck" replay --info "$live/at-sea.mcap" | head -3

