#!/usr/bin/env bash
# Cyclone DDS receives what Fast DDS publishes. In one network namespace (so that nothing
# reaches a real network: a veth pair inside it carries the multicast discovery of both
# implementations), the Fast DDS fusion service fuses the recorded at-sea run
# (tests/data/recordings/at-sea.mcap: its star observations, calibrations and INS rates, played
# by `astrodeck replay`), and two subscribers take the fused ShipAttitude and the
# RadarMountAttitude: astrodeck_cyclone_subscriber (Cyclone DDS 0.10, types from idlc) and
# astrodeck_attitude_consumer (Fast DDS). Checked: the Cyclone side receives the fused epochs
# and the mounts, and every epoch both received carries the same status, heads and angles.
#
# Fast DDS' shared-memory transport is invisible to Cyclone: the services use their network
# profile (shared memory + UDPv4), and Fast DDS talks UDP to the Cyclone participant. No DDS
# Security (Cyclone with security is known not to interoperate with Fast DDS 2.9).
#
#   test_cyclone.sh SOURCE_DIR BUILD_DIR CYCLONE_SUBSCRIBER|missing
set -euo pipefail
src="$1"; build="$2"; subscriber="$3"
cd "$src"
fail() { printf '[cyclone] FAIL: %s\n' "$*" >&2; exit 1; }
log() { printf '[cyclone %s] %s\n' "$(date +%T)" "$*"; }
[ "$subscriber" != missing ] || fail "Cyclone DDS was not found at configure time: install cyclonedds-dev and cyclonedds-tools (bash tools/setup.sh deps), then re-run cmake"
[ "$(id -u)" -eq 0 ] || { echo "needs root (a network namespace keeps the test off the network): skipped"; exit 77; }
astrodeck="$build/services/cli/astrodeck"
fusion="$build/services/fusion/astrodeck-fusion"
consumer="$build/tests/multihost/astrodeck_attitude_consumer"
work="$build/tests/cyclone/run"
rm -rf "$work"; mkdir -p "$work"
ns="adcy$(( $$ % 100000 ))"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null || true; done
  ip netns del "$ns" 2>/dev/null || true
  exit $rc
}
trap cleanup EXIT INT TERM
ip netns add "$ns"
ip -n "$ns" link set lo up
# A veth pair with both ends inside: an interface that multicasts (lo does not), whose
# multicast loops back to the namespace's own sockets.
ip -n "$ns" link add d0 type veth peer name d1
ip -n "$ns" addr add 10.232.0.1/24 dev d0
ip -n "$ns" link set d0 up
ip -n "$ns" link set d1 up
ip -n "$ns" route add default dev d0
start_in() { exec ip netns exec "$ns" "$@"; }

domain=$(( 150 + $$ % 50 ))
dds=(--domain "$domain" --dds-profile astrodeck_participant)
(start_in "$subscriber" "$domain" 240) >"$work/cyclone.out" 2>"$work/cyclone.err" &
cyclone_pid=$!; pids+=("$cyclone_pid")
(start_in "$consumer" --domain "$domain" --profile astrodeck_participant --timeout-s 240) >"$work/fastdds.out" 2>"$work/fastdds.err" &
consumer_pid=$!; pids+=("$consumer_pid")
(start_in "$fusion" --config config/fusion.yaml "${dds[@]}") 2>"$work/fusion.log" &
pids+=("$!")
for _ in $(seq 300); do grep -q '^matched ship_attitude' "$work/cyclone.out" && break; sleep 0.1; done
grep -q '^matched ship_attitude' "$work/cyclone.out" || fail "Cyclone never matched fusion's ShipAttitude writer in 30 s: $(cat "$work/cyclone.err")"
log "Cyclone matched the Fast DDS fusion service; replaying the recorded sea run"
# --wait: the replay waits for fusion's readers of the recorded topics before the first message.
start_in_fg() { ip netns exec "$ns" "$@"; }
start_in_fg "$astrodeck" replay tests/data/recordings/at-sea.mcap --topics star_observations,installation_calibration,angular_rate \
  --wait 30 "${dds[@]}" >"$work/replay.out" 2>&1 || fail "replay failed: $(tail -3 "$work/replay.out")"
sleep 2   # the last epochs in flight
kill -TERM "$cyclone_pid" "$consumer_pid"
wait "$cyclone_pid" || true
wait "$consumer_pid" || true
grep -q '^summary' "$work/cyclone.out" || fail "the Cyclone subscriber printed no summary: $(cat "$work/cyclone.err")"
log "Cyclone: $(grep '^summary' "$work/cyclone.out"); Fast DDS: $(grep '^summary' "$work/fastdds.out" | cut -d' ' -f1-6)"

# Every epoch both subscribers received: the same line (status, heads, heading, pitch, roll).
grep '^ship ' "$work/cyclone.out" | sort -k4 >"$work/cyclone.ships"
grep '^ship ' "$work/fastdds.out" | sort -k4 >"$work/fastdds.ships"
common=$(join -1 4 -2 4 "$work/cyclone.ships" "$work/fastdds.ships" | wc -l)
differ=$(join -1 4 -2 4 "$work/cyclone.ships" "$work/fastdds.ships" | awk '$2 != $8 || $3 != $9 || $4 != $10 || $5 != $11 || $6 != $12' | wc -l)
ok=$(grep -c '^ship OK 3 ' "$work/cyclone.ships" || true)
mounts=$(grep -c '^mount ' "$work/cyclone.out" || true)
log "epochs received by both: $common, of them different: $differ; Cyclone: $ok fused OK (both heads), $mounts mount attitudes"
[ "$common" -ge 50 ] || fail "only $common fused epochs reached both subscribers"
[ "$differ" -eq 0 ] || fail "$differ epochs differ between Cyclone and Fast DDS: $(join -1 4 -2 4 "$work/cyclone.ships" "$work/fastdds.ships" | awk '$2 != $8 || $5 != $11' | head -2)"
[ "$ok" -ge 50 ] || fail "only $ok fused epochs with both heads at the Cyclone subscriber"
[ "$mounts" -ge 50 ] || fail "only $mounts RadarMountAttitude samples at the Cyclone subscriber"
# The values are a ship's: heading in [0, 360), pitch and roll within the seaway.
awk '$1 == "ship" && $2 == "OK" && ($5 < 0 || $5 >= 360 || $6 < -10 || $6 > 10 || $7 < -15 || $7 > 15) { bad++ } END { exit bad > 0 }' \
  "$work/cyclone.ships" || fail "an OK attitude outside any plausible range at the Cyclone subscriber"
log "PASS"
