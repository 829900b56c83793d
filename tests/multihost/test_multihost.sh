#!/usr/bin/env bash
# The multi-host test. Four network namespaces stand in for four ship computers, each with a
# veth link to one bridge (a switch): the A1 host (10.231.0.1), the A2 host (.2), the fusion
# host (.3, which also carries the camera network: the simulator publishes both heads' frames
# from there) and a consumer host (.4, a radar's computer: astrodeck_attitude_consumer). Every
# process is the real one: astrodeck simulate --publish, astrodeck-sensor x2, astrodeck-fusion,
# and in discovery-server mode Debian's fast-discovery-server on the fusion host.
#
#   test_multihost.sh calibrate SOURCE_DIR BUILD_DIR       both heads' dock calibrations (fixture)
#   test_multihost.sh simple|ds SOURCE_DIR BUILD_DIR       the run, with simple (multicast)
#                                                          discovery or a discovery server
#
# The run: fusion must fuse both heads; A1's link then goes down for 12 s (longer than the
# 10 s participant lease, so the hosts forget each other) and comes back. Checked:
#   - the consumer sees fused (OK, both heads), then single (DEGRADED, A2 alone), then fused
#     again, and never a valid attitude older than one it already had (`backwards`);
#   - per-head routing: each sensor host receives its own head's frames only (rx bytes against
#     the 2 MiB frames the simulator published for that head; another head's would double it);
#   - discovery-server mode: no discovery multicast reaches the consumer host (at most a few
#     IGMP reports; simple discovery's hundred and more are counted too, as the contrast);
#   - every namespace, veth and the bridge are removed on exit, also on failure. The bridge
#     has no address in the root namespace: no traffic leaves the namespaces.
# Needs root (CI runs as root); exits 77 (skipped) otherwise. Writes BUILD_DIR/tests/multihost/MODE/.
set -euo pipefail
mode="$1"; src="$2"; build="$3"
cd "$src"
astrodeck="$build/services/cli/astrodeck"
sensor="$build/services/sensor/astrodeck-sensor"
fusion="$build/services/fusion/astrodeck-fusion"
consumer="$build/tests/multihost/astrodeck_attitude_consumer"
cache="$build/test-data/cache"
cal="$build/tests/multihost/calibration"
log() { printf '[multihost %s %s] %s\n' "$mode" "$(date +%T)" "$*"; }
fail() { printf '[multihost %s] FAIL: %s\n' "$mode" "$*" >&2; exit 1; }

if [ "$mode" = calibrate ]; then
  # A simulated dock night per head, calibrated as in dock (no DDS: files only).
  rm -rf "$cal.tmp"; mkdir -p "$cal.tmp"
  "$astrodeck" simulate config/scenarios/paper-dock.yaml --frames 20 --out "$cal.tmp/dock" >/dev/null
  for s in 1 2; do
    "$astrodeck" calibrate "$cal.tmp/dock/A$s" --sensor "config/sensors/a$s.yaml" --summary-only \
      --out "$cal.tmp/cal-a$s.yaml" --cache-dir "$cache"
  done
  rm -rf "$cal"; mv "$cal.tmp" "$cal"
  exit 0
fi
case "$mode" in simple|ds) ;; *) echo "usage: test_multihost.sh calibrate|simple|ds SOURCE_DIR BUILD_DIR" >&2; exit 2 ;; esac
[ "$(id -u)" -eq 0 ] || { echo "the multi-host test needs root (network namespaces): skipped"; exit 77; }
command -v ip >/dev/null || fail "ip (iproute2) is missing"
[ -f "$cal/cal-a1.yaml" ] && [ -f "$cal/cal-a2.yaml" ] || fail "no calibrations in $cal: run the MultiHost.DockCalibration test first"

work="$build/tests/multihost/$mode"
rm -rf "$work"; mkdir -p "$work"
# Names unique to this run (interface names have at most 15 characters).
tag="ad$(( $$ % 100000 ))${mode:0:1}"
hosts=(a1 a2 fu co)
bridge="${tag}br"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for h in "${hosts[@]}"; do
    if ip netns list | grep -qw "$tag$h"; then
      for p in $(ip netns pids "$tag$h" 2>/dev/null); do kill -KILL "$p" 2>/dev/null || true; done
      ip netns del "$tag$h" 2>/dev/null || true
    fi
  done
  ip link del "$bridge" 2>/dev/null || true
  # The killed processes' shared-memory ports (/dev/shm is the host's, namespaces share it).
  fastdds shm clean >/dev/null 2>&1 || true
  exit $rc
}
trap cleanup EXIT INT TERM

# --- the network -----------------------------------------------------------------------------
ip link add "$bridge" type bridge
ip link set "$bridge" type bridge mcast_snooping 0   # a plain switch: multicast to every port
ip link set "$bridge" up
for i in 0 1 2 3; do
  h="${hosts[$i]}"; ns="$tag$h"
  ip netns add "$ns"
  ip link add "${tag}v$i" type veth peer name "${tag}p$i"
  ip link set "${tag}v$i" netns "$ns"
  ip -n "$ns" link set "${tag}v$i" name eth0
  ip link set "${tag}p$i" master "$bridge" up
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1
  ip -n "$ns" addr add "10.231.0.$((i + 1))/24" dev eth0
  ip -n "$ns" link set lo up
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add default dev eth0   # multicast (239.255.0.1) leaves through eth0
done
on() { local h="$1"; shift; ip netns exec "$tag$h" "$@"; }
# For background processes: `exec` makes the job's pid ($!) the process itself, so that a
# SIGTERM reaches it (a shell function sent to the background would run in a subshell).
start_on() { local h="$1"; shift; exec ip netns exec "$tag$h" "$@"; }
counter() { on "$1" cat "/sys/class/net/eth0/statistics/$2"; }
# IP multicast packets a host received (veth does not count them in its link statistics).
mcast_in() { on "$1" awk '/^IpExt:/ { if (!n) { for (i = 1; i <= NF; i++) if ($i == "InMcastPkts") c = i; n = 1 } else print $c }' /proc/net/netstat; }

domain=$(( 150 + $$ % 50 ))
dds_env=()
if [ "$mode" = ds ]; then
  profile=astrodeck_participant_ds
  dds_env=(env ASTRODECK_DISCOVERY_SERVER=10.231.0.3:11811)
  (start_on fu fast-discovery-server -i 0 -l 10.231.0.3 -p 11811) >"$work/discovery-server.log" 2>&1 &
  pids+=("$!")
else
  profile=astrodeck_participant
fi
dds=(--domain "$domain" --dds-profile "$profile")
log "4 hosts on bridge $bridge, domain $domain, profile $profile"

mcast_co_start=$(mcast_in co)
(start_on co "${dds_env[@]}" "$consumer" --domain "$domain" --profile "$profile" --timeout-s 300) >"$work/consumer.out" 2>"$work/consumer.err" &
consumer_pid=$!; pids+=("$consumer_pid")
(start_on fu "${dds_env[@]}" "$fusion" --config config/fusion.yaml "${dds[@]}") 2>"$work/fusion.log" &
pids+=("$!")
for s in 1 2; do
  (start_on "a$s" "${dds_env[@]}" "$sensor" --config "config/sensors/a$s.yaml" --environment config/site-at-sea.yaml \
    --mode measure --calibration-file "$cal/cal-a$s.yaml" --cache-dir "$cache" "${dds[@]}") 2>"$work/sensor-a$s.log" &
  pids+=("$!")
done
rx_a1_start=$(counter a1 rx_bytes); rx_a2_start=$(counter a2 rx_bytes)
frames=300
(start_on fu "${dds_env[@]}" "$astrodeck" simulate config/scenarios/at-sea.yaml --publish --frames "$frames" --rate 0.5 \
  "${dds[@]}" --wait-for-readers 2) >"$work/simulate.out" 2>"$work/simulate.err" &
simulate_pid=$!; pids+=("$simulate_pid")

# Waits up to $1 s for $2 lines of the consumer's output after line $3 matching $4.
wait_lines() {
  local limit=$1 want=$2 after=$3 pattern=$4 t=0
  while [ "$t" -lt $((limit * 10)) ]; do
    [ "$(tail -n +"$((after + 1))" "$work/consumer.out" | grep -c -E "$pattern" || true)" -ge "$want" ] && return 0
    kill -0 "$simulate_pid" 2>/dev/null || { tail -3 "$work/simulate.err" >&2; return 1; }
    sleep 0.1; t=$((t + 1))
  done
  return 1
}
lines() { wc -l <"$work/consumer.out"; }
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

wait_lines 120 20 0 '^ship OK 3 ' || fail "no 20 fused epochs at the consumer within 120 s (logs in $work)"
log "fused at the consumer ($(grep -c '^ship OK 3 ' "$work/consumer.out") epochs); A1's link goes down"
mark=$(lines)
t_down=$(date +%s.%N)
ip link set "${tag}p0" down
wait_lines 30 1 "$mark" '^ship DEGRADED 2 ' || fail "fusion did not go single (A2 alone) within 30 s of A1's link going down"
log "single (A2 alone) at the consumer after $(since "$t_down") s"
sleep 12   # the outage: longer than the 10 s participant lease
mark=$(lines)
t_up=$(date +%s.%N)
ip link set "${tag}p0" up
wait_lines 60 5 "$mark" '^ship OK 3 ' || fail "fusion did not fuse both heads again within 60 s of A1's link coming back"
log "fused again at the consumer after $(since "$t_up") s"

wait "$simulate_pid" || fail "the simulator failed: $(tail -3 "$work/simulate.err")"
rx_a1=$(( $(counter a1 rx_bytes) - rx_a1_start )); rx_a2=$(( $(counter a2 rx_bytes) - rx_a2_start ))
mcast_co=$(( $(mcast_in co) - mcast_co_start ))
sleep 1
kill -TERM "$consumer_pid"; wait "$consumer_pid" || true
summary=$(grep '^summary ' "$work/consumer.out") || fail "the consumer printed no summary: $(cat "$work/consumer.err")"
log "$summary"

# --- checks ----------------------------------------------------------------------------------
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$summary"; }
[ "$(field backwards)" = 0 ] || fail "$(field backwards) valid attitudes older than one already received"
[ "$(field mounts)" -gt 0 ] || fail "no RadarMountAttitude reached the consumer"
runs=$(field runs)
grep -qE '(^|,)OK:[0-9]+,(.*,)?DEGRADED:[0-9]+,(.*,)?OK:[0-9]+' <<<"$runs" || fail "status runs '$runs' are not fused, single, fused"
# Per-head routing: a head's frames are 1024 x 1024 x 2 bytes. A2's host receives A2's 300
# frames (and the small topics, headers and retransmitted fragments: up to 1.5 times); were
# A1's frames sent to it too, it would be at least twice that.
frame_bytes=$(( 1024 * 1024 * 2 ))
head_bytes=$(( frames * frame_bytes ))
mib() { awk -v b="$1" 'BEGIN { printf "%.1f", b / 1048576 }'; }
log "traffic: A2 host received $(mib "$rx_a2") MiB for its $frames frames of $(mib "$head_bytes") MiB; A1 host $(mib "$rx_a1") MiB (12 s of its link down)"
[ "$rx_a2" -ge $(( head_bytes * 9 / 10 )) ] || fail "A2's host received $(mib "$rx_a2") MiB, less than its own frames"
[ "$rx_a2" -le $(( head_bytes * 15 / 10 )) ] || fail "A2's host received $(mib "$rx_a2") MiB: more than its own frames (not routed per head?)"
[ "$rx_a1" -le $(( head_bytes * 15 / 10 )) ] || fail "A1's host received $(mib "$rx_a1") MiB: more than its own frames"
log "multicast packets received by the consumer host: $mcast_co"
# Fast DDS 2.9's discovery-server clients still join 239.255.0.1 (they never send to it), so
# the other hosts' IGMP membership reports of that join arrive: a handful. Simple discovery's
# announcements (every 3 s from each of 5 participants, plus their bursts at start and after
# the outage) are well over a hundred in the same run.
if [ "$mode" = ds ]; then
  [ "$mcast_co" -le 10 ] || fail "$mcast_co multicast packets reached the consumer host with the discovery server (IGMP reports are at most a few)"
else
  [ "$mcast_co" -ge 50 ] || fail "only $mcast_co multicast packets with simple discovery (is the test measuring the right interface?)"
fi
log "PASS"
