#!/usr/bin/env bash
# DDS Security with real processes (Fast DDS 2.9.1's builtin PKI-DH, Access-Permissions and
# AES-GCM-GMAC), on shared memory only (nothing on the network):
#
#   test_security.sh unauthenticated|unpermitted|documents SOURCE_DIR BUILD_DIR
#
# unauthenticated: the fusion service (identity fusion) fuses the recorded sea run, replayed by
#   the test-only player identity (make_security.sh --with-player); a participant without certificates receives none of it, and
#   the fake ShipAttitudes it publishes reach no authenticated reader. The recorder identity
#   records fusion's attitudes and both heads' observations.
# unpermitted: a valid certificate without the permission (the consumer's) cannot create a
#   ShipAttitude or CalibrationCommand writer; neither it nor an unauthenticated participant
#   makes the sensor service start a calibration; the operator's identity does. Each head's
#   identity reaches fusion on its own topics (astrodeck/A1/star_observations), and A2's
#   identity cannot create a writer on A1's.
# documents: a tampered and an expired permissions document are refused, by a probe and by
#   the fusion service, naming the file and the reason.
set -euo pipefail
mode="$1"; src="$2"; build="$3"
cd "$src"
probe="$build/tests/security/astrodeck_security_probe"
fusion="$build/services/fusion/astrodeck-fusion"
sensor="$build/services/sensor/astrodeck-sensor"
astrodeck="$build/services/cli/astrodeck"
work="$build/tests/security/$mode"
rm -rf "$work"; mkdir -p "$work"
fail() { printf '[security %s] FAIL: %s\n' "$mode" "$*" >&2; exit 1; }
log() { printf '[security %s] %s\n' "$mode" "$*"; }
pids=()
cleanup() { local rc=$?; for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done; exit $rc; }
trap cleanup EXIT INT TERM

bash deploy/security/make_security.sh "$work/pki" --days 30 --with-player >/dev/null
domain=$(( 100 + $$ % 100 ))
profile=astrodeck_participant_local
export ASTRODECK_SECURITY_DIR="$work/pki"
as() { local id="$1"; shift; if [ "$id" = none ]; then env -u ASTRODECK_SECURITY_DIR -u ASTRODECK_SECURITY_IDENTITY "$@"; else ASTRODECK_SECURITY_IDENTITY="$id" "$@"; fi; }
# For background processes, in a subshell: `exec` makes the job's pid the process itself, so
# that a SIGTERM reaches it.
bg_as() { local id="$1"; shift; if [ "$id" = none ]; then exec env -u ASTRODECK_SECURITY_DIR -u ASTRODECK_SECURITY_IDENTITY "$@"; else ASTRODECK_SECURITY_IDENTITY="$id" exec "$@"; fi; }
# Waits up to $1 s for file $2 to contain $3.
wait_for() { local t=0; while [ "$t" -lt $(( $1 * 10 )) ]; do grep -q -- "$3" "$2" 2>/dev/null && return 0; sleep 0.1; t=$((t + 1)); done; return 1; }

case "$mode" in
unauthenticated)
  (bg_as fusion "$fusion" --config config/fusion.yaml --domain "$domain" --dds-profile "$profile") 2>"$work/fusion.log" &
  pids+=("$!")
  (bg_as consumer "$probe" --domain "$domain" --profile "$profile" listen 200) >"$work/consumer.out" 2>"$work/consumer.err" &
  consumer=$!; pids+=("$consumer")
  (bg_as none "$probe" --domain "$domain" --profile "$profile" listen 200) >"$work/intruder.out" 2>"$work/intruder.err" &
  intruder=$!; pids+=("$intruder")
  (bg_as none "$probe" --domain "$domain" --profile "$profile" fake-ship 100 321) >"$work/intruder-fake.out" 2>&1 &
  faker=$!; pids+=("$faker")
  wait_for 30 "$work/fusion.log" "running" || fail "fusion did not start: $(tail -3 "$work/fusion.log")"
  # The recorder identity records fusion's output and both heads' observations (it may only
  # subscribe); it says when every topic has a writer: fusion's, and the player's below.
  (bg_as recorder "$astrodeck" record --out "$work/secure.mcap" --topics ship_attitude,star_observations \
    --wait-for-writers 1 --domain "$domain" --dds-profile "$profile") >"$work/record.out" 2>"$work/record.err" &
  recorder=$!; pids+=("$recorder")
  # The test's player identity replays both heads' recorded observations and calibrations.
  as player "$astrodeck" replay tests/data/recordings/at-sea.mcap --topics star_observations,installation_calibration \
    --rate 2 --wait 30 --domain "$domain" --dds-profile "$profile" >"$work/replay.out" 2>&1 || fail "replay: $(tail -3 "$work/replay.out")"
  wait "$faker" || true
  sleep 1
  kill -TERM "$consumer" "$intruder" "$recorder"; wait "$consumer" || true; wait "$intruder" || true
  wait "$recorder" || fail "record: $(tail -3 "$work/record.err")"
  "$astrodeck" replay --info "$work/secure.mcap" >"$work/secure.info" || fail "the secure recording: $(cat "$work/secure.info")"
  recorded_fused=$(awk '$2 == "astrodeck/ship_attitude" {print $NF}' "$work/secure.info")
  recorded_observations=$(awk '$2 == "astrodeck/star_observations" {print $NF}' "$work/secure.info")
  log "recorder identity: ${recorded_fused:-0} ship attitudes and ${recorded_observations:-0} observations recorded"
  [ "${recorded_fused:-0}" -ge 20 ] || fail "the recorder identity recorded ${recorded_fused:-0} ship attitudes: $(tail -3 "$work/record.err")"
  [ "${recorded_observations:-0}" -ge 20 ] || fail "the recorder identity recorded ${recorded_observations:-0} observations"
  c=$(cat "$work/consumer.out"); i=$(cat "$work/intruder.out")
  log "consumer (authenticated): $c; intruder (no certificate): $i; $(cat "$work/intruder-fake.out")"
  [[ "$c" =~ fused=([0-9]+)\ fake321=([0-9]+) ]] || fail "the consumer printed '$c'"
  [ "${BASH_REMATCH[1]}" -ge 20 ] || fail "the authenticated consumer received only ${BASH_REMATCH[1]} fused attitudes"
  [ "${BASH_REMATCH[2]}" -eq 0 ] || fail "the authenticated consumer took ${BASH_REMATCH[2]} attitudes from the unauthenticated writer"
  [[ "$i" =~ fused=([0-9]+) ]] || fail "the intruder printed '$i'"
  [ "${BASH_REMATCH[1]}" -eq 0 ] || fail "the unauthenticated participant received ${BASH_REMATCH[1]} fused attitudes"
  ;;
unpermitted)
  (bg_as sensor-A1 "$sensor" --config config/sensors/a1.yaml --environment config/site.yaml --mode measure \
    --calibration-file "$work/cal-a1.yaml" --cache-dir "$build/test-data/cache" --domain "$domain" --dds-profile "$profile") \
    2>"$work/sensor.log" &
  pids+=("$!")
  wait_for 60 "$work/sensor.log" "running on domain" || fail "the sensor service did not start: $(tail -3 "$work/sensor.log")"
  grep -q "not publishing this head's ship attitude" "$work/sensor.log" || fail "the sensor service should not hold a ShipAttitude writer (not granted)"
  set +e
  as consumer "$probe" --domain "$domain" --profile "$profile" fake-ship 5 322 >"$work/consumer-fake.out" 2>&1; rc_fake=$?
  as consumer "$probe" --domain "$domain" --profile "$profile" command start A1 >"$work/consumer-command.out" 2>&1; rc_command=$?
  as none "$probe" --domain "$domain" --profile "$profile" command start A1 >"$work/intruder-command.out" 2>&1; rc_intruder=$?
  set -e
  # A head's identity speaks for its own head only: fusion's identity listens to every head's
  # observations; A2's identity tries to write 20 on A1's topic (frame_seq 9000..) and writes
  # 20 on its own (2000..), A1's identity 20 on its own (1000..).
  (bg_as fusion "$probe" --domain "$domain" --profile "$profile" listen-observations 120) >"$work/observations.out" 2>&1 &
  listener=$!; pids+=("$listener")
  sleep 1
  set +e
  as sensor-A2 "$probe" --domain "$domain" --profile "$profile" observations A1 20 9000 >"$work/a2-as-a1.out" 2>&1; rc_a2_as_a1=$?
  set -e
  as sensor-A2 "$probe" --domain "$domain" --profile "$profile" observations A2 20 2000 >"$work/a2-as-a2.out" 2>&1 ||
    fail "A2's own observations: $(tail -1 "$work/a2-as-a2.out")"
  as sensor-A1 "$probe" --domain "$domain" --profile "$profile" observations A1 20 1000 >"$work/a1-as-a1.out" 2>&1 ||
    fail "A1's own observations: $(tail -1 "$work/a1-as-a1.out")"
  # A forger on A2's host: it grants itself A1's topics in a permissions document signed by a
  # permissions CA of its own (its local checks pass); the other participants verify its
  # document against the real permissions CA, so nothing it writes as A1 (9500..) arrives.
  forged="$work/forged"; cp -r "$work/pki" "$forged"
  (cd "$forged" && umask 077 &&
    openssl ecparam -name prime256v1 -genkey -noout -out permissions_ca.key 2>/dev/null &&
    openssl req -x509 -new -key permissions_ca.key -sha256 -days 30 -subj "/C=CN/O=astrodeck/CN=astrodeck permissions CA" \
      -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
      -out permissions_ca.pem &&
    sed -i 's|<topic>astrodeck/A2/star_observations</topic>|&<topic>astrodeck/A1/star_observations</topic>|' permissions.xml &&
    for doc in governance permissions; do
      openssl smime -sign -in "$doc.xml" -text -out "$doc.p7s" -signer permissions_ca.pem -inkey permissions_ca.key || exit 1
    done) || fail "could not forge the permissions"
  grep -q "<topic>astrodeck/A1/star_observations</topic>" "$forged/permissions.xml" || fail "the forged grant was not written"
  set +e
  ASTRODECK_SECURITY_DIR="$forged" as sensor-A2 "$probe" --domain "$domain" --profile "$profile" observations A1 20 9500 \
    >"$work/forger.out" 2>&1; rc_forger=$?
  set -e
  log "the forger (A2's identity, self-signed grant for A1's topic): exit $rc_forger, $(tail -1 "$work/forger.out" | cut -c1-160)"
  [ "$rc_forger" -eq 0 ] || fail "the forger's own participant refused its forged documents, so the remote check is untested"
  kill -TERM "$listener"; wait "$listener" || true
  heard=$(grep '^observations' "$work/observations.out") || fail "the observation listener printed nothing"
  log "fusion's identity heard: $heard (1000s: A1 as A1, 2000s: A2 as A2, 9000s: A2 writing as A1, 9500s: the forger)"
  log "A2's identity on A1's topic: exit $rc_a2_as_a1, $(grep -h '^refused' "$work/a2-as-a1.out" | cut -c1-160)"
  [[ "$heard" =~ 1000s=([0-9]+) ]] && [ "${BASH_REMATCH[1]}" -ge 15 ] || fail "A1's own observations did not arrive: $heard"
  [[ "$heard" =~ 2000s=([0-9]+) ]] && [ "${BASH_REMATCH[1]}" -ge 15 ] || fail "A2's own observations did not arrive: $heard"
  [[ "$heard" =~ 9000s= ]] && fail "observations A2's identity wrote as A1 arrived: $heard"
  [[ "$heard" =~ 9500s= ]] && fail "observations the forger wrote as A1 arrived: $heard"
  [ "$rc_a2_as_a1" -eq 3 ] && grep -q "astrodeck/A1/star_observations" "$work/a2-as-a1.out" &&
    grep -q "permissions do not grant" "$work/a2-as-a1.out" || fail "A2's identity was not refused a writer on A1's topic"
  log "consumer's ShipAttitude: exit $rc_fake, $(grep -h '^refused' "$work/consumer-fake.out" | cut -c1-140)"
  log "consumer's CalibrationCommand: exit $rc_command; intruder's: exit $rc_intruder, $(tail -1 "$work/intruder-command.out")"
  [ "$rc_fake" -eq 3 ] && grep -q "permissions do not grant" "$work/consumer-fake.out" || fail "the consumer's ShipAttitude writer was not refused"
  [ "$rc_command" -eq 3 ] || fail "the consumer's CalibrationCommand writer was not refused"
  grep -q "no reader matched" "$work/intruder-command.out" || fail "the unauthenticated command writer matched the sensor service"
  ! grep -q "dock calibration started" "$work/sensor.log" || fail "the sensor service acted on a command it must not accept"
  as operator "$probe" --domain "$domain" --profile "$profile" command start A1 >"$work/operator-command.out" 2>&1 ||
    fail "the operator's command: $(tail -2 "$work/operator-command.out")"
  wait_for 20 "$work/sensor.log" "dock calibration started" || fail "the operator's START did not reach the sensor service"
  log "the operator's START started the dock calibration"
  ;;
documents)
  cp -r "$work/pki" "$work/tampered"; cp -r "$work/pki" "$work/expired"
  sed -i 's|<topic>astrodeck/weather</topic>|<topic>astrodeck/weathe2</topic>|' "$work/tampered/permissions.p7s"
  sed -i 's|<not_before>[^<]*</not_before><not_after>[^<]*</not_after>|<not_before>2019-01-01T00:00:00</not_before><not_after>2020-01-01T00:00:00</not_after>|' \
    "$work/expired/permissions.xml"
  (cd "$work/expired" && openssl smime -sign -in permissions.xml -text -out permissions.p7s -signer permissions_ca.pem -inkey permissions_ca.key)
  for case_ in tampered:"signature does not verify against the permissions CA" expired:"expired on 2020-01-01T00:00:00"; do
    dir="${case_%%:*}"; want="${case_#*:}"
    set +e
    ASTRODECK_SECURITY_DIR="$work/$dir" as fusion "$probe" --domain "$domain" --profile "$profile" listen 1 >"$work/$dir-probe.out" 2>&1; rc=$?
    ASTRODECK_SECURITY_DIR="$work/$dir" as fusion timeout 30 "$fusion" --config config/fusion.yaml --domain "$domain" \
      --dds-profile "$profile" >"$work/$dir-fusion.out" 2>&1; rc_fusion=$?
    set -e
    log "$dir: probe exit $rc: $(grep -h '^participant refused' "$work/$dir-probe.out" | cut -c1-200)"
    [ "$rc" -eq 4 ] && grep -q "$want" "$work/$dir-probe.out" || fail "$dir permissions not refused with '$want': $(tail -2 "$work/$dir-probe.out")"
    [ "$rc_fusion" -ne 0 ] && [ "$rc_fusion" -ne 124 ] && grep -q "$want" "$work/$dir-fusion.out" ||
      fail "the fusion service with $dir permissions: exit $rc_fusion, $(tail -2 "$work/$dir-fusion.out")"
    grep -q "$work/$dir/permissions.p7s" "$work/$dir-fusion.out" || fail "the fusion service's error does not name the file"
  done
  ;;
*) echo "usage: test_security.sh unauthenticated|unpermitted|documents SOURCE_DIR BUILD_DIR" >&2; exit 2 ;;
esac
log "PASS"
