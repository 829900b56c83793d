#!/usr/bin/env bash
# Regenerates the recorded streams under tests/data/recordings from the simulator through the
# real services, each in its own process over DDS (shared memory), recorded by `astrodeck
# record`. Run it on purpose (and commit the result) when a message type, the pipeline or
# fusion changes what the services publish; the tests replay these files and compare the
# services' outputs with what they hold, so they never drift by accident.
#
#   bash tools/make_recordings.sh [BUILD_DIR=build]
#
# Writes (a few MB in all):
#   dock-images.mcap  the paper's dock night, first 2 frames per head: the raw images, the
#                  reference, weather and position, and what the sensor services made of them
#                  (star observations, sensor attitudes): replayed into the sensor services
#   dock.mcap      the same night, first 40 frames per head, without images: both heads'
#                  star observations, sensor and single-head attitudes, their calibrations,
#                  the reference, weather and position, and the fused ship attitude
#   at-sea.mcap    10 s at sea, both heads fused: observations, attitudes, calibrations, the
#                  INS rates, and the fused outputs (ship attitude, mounts, head alignment)
#   fault.mcap     the same stretch with A2 killed (-9) after 4 s and restarted 3 s later
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"
case "$build" in /*) ;; *) build="$here/$build" ;; esac
cd "$here"
astrodeck="$build/services/cli/astrodeck"
sensor="$build/services/sensor/astrodeck-sensor"
fusion="$build/services/fusion/astrodeck-fusion"
out="$here/tests/data/recordings"
work="$(mktemp -d)"
domain="${ASTRODECK_RECORDING_DOMAIN:-77}"
dds=(--domain "$domain" --dds-profile astrodeck_participant_local)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
log() { printf '[recordings] %s\n' "$*" >&2; }
mkdir -p "$out"

log "calibrating both heads from 20 simulated dock frames"
"$astrodeck" simulate config/scenarios/paper-dock.yaml --frames 20 --out "$work/dock20" >/dev/null
for s in 1 2; do
  "$astrodeck" calibrate "$work/dock20/A$s" --sensor "config/sensors/a$s.yaml" --summary-only \
    --out "$work/cal-a$s.yaml" >/dev/null
done

start_sensor() {  # head, log file[, environment file]
  "$sensor" --config "config/sensors/a$1.yaml" --environment "${3:-config/site.yaml}" --mode measure \
    --calibration-file "$work/cal-a$1.yaml" "${dds[@]}" 2>"$2" &
  pids+=("$!")
  eval "sensor_$1=$!"
}
stop_all() {
  kill -TERM "${pids[@]}" 2>/dev/null || true
  wait "${pids[@]}" 2>/dev/null || true
  pids=()
}
# record NAME TOPICS: starts the recorder (its pid in $recorder).
record() {
  rm -f "$out/$1.mcap" "$out/$1.mcap.part"
  "$astrodeck" record --out "$out/$1.mcap" --topics "$2" "${dds[@]}" >"$work/$1-record.log" 2>&1 &
  recorder=$!
}
finish_record() {
  kill -INT "$recorder"
  wait "$recorder"
  cat "$work/$1-record.log" >&2
}
inputs=star_observations,sensor_attitude,installation_calibration,angular_rate,ship_position,weather,reference_attitude
outputs=ship_attitude,radar_mount_attitude,head_alignment

log "dock-images.mcap and dock.mcap"
start_sensor 1 "$work/dock-a1.log"
start_sensor 2 "$work/dock-a2.log"
"$fusion" --config config/fusion.yaml "${dds[@]}" 2>"$work/dock-fusion.log" &
pids+=("$!")
record dock-images "$inputs,$outputs,raw_image"
sleep 3
"$astrodeck" simulate config/scenarios/paper-dock.yaml --publish --frames 2 --rate 0.25 "${dds[@]}" \
  --wait-for-readers 4 >/dev/null
sleep 2
finish_record dock-images
record dock "$inputs,$outputs"
sleep 3
"$astrodeck" simulate config/scenarios/paper-dock.yaml --publish --frames 40 --rate 0.5 "${dds[@]}" \
  --wait-for-readers 2 >/dev/null
sleep 2
finish_record dock
stop_all

log "at-sea.mcap"
run_at_sea() {  # name, fault (0|1)
  start_sensor 1 "$work/$1-a1.log" config/site-at-sea.yaml
  start_sensor 2 "$work/$1-a2.log" config/site-at-sea.yaml
  "$fusion" --config config/fusion.yaml "${dds[@]}" 2>"$work/$1-fusion.log" &
  pids+=("$!")
  record "$1" "$inputs,$outputs"
  sleep 3
  "$astrodeck" simulate config/scenarios/at-sea.yaml --publish --frames 100 --rate 0.5 "${dds[@]}" \
    --wait-for-readers 2 >/dev/null &
  local simulate=$!
  if [ "$2" = 1 ]; then
    sleep 8   # 4 s of scenario time at rate 0.5
    kill -KILL "$sensor_2"
    log "A2 killed"
    sleep 6
    start_sensor 2 "$work/$1-a2-restarted.log" config/site-at-sea.yaml
    log "A2 restarted"
  fi
  wait "$simulate"
  sleep 2
  finish_record "$1"
  stop_all
}
run_at_sea at-sea 0
run_at_sea fault 1

for f in dock-images dock at-sea fault; do "$astrodeck" replay --info "$out/$f.mcap"; done
du -h "$out"/*.mcap
