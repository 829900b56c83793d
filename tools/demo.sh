#!/usr/bin/env bash
# The end-to-end demo. It grows as capabilities land; today it checks the bundled
# configuration, shows the geometry of both sensors at the paper's dock heading, places
# catalog stars through the full apparent-place chain with refraction, simulates the
# paper's dock night into frame folders, solves the A1 frames, and lists the DDS topics.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"
case "$build" in /*) ;; *) build="$here/$build" ;; esac
cd "$here"
astrodeck="$build/services/cli/astrodeck"

step() { printf '\n== %s\n' "$*"; }

step "astrodeck --help"
"$astrodeck" --help

step "check the bundled configuration"
"$astrodeck" config check config/sensors/a1.yaml config/sensors/a2.yaml config/site.yaml config/fusion.yaml

# Paper: true heading 46 deg 28' 28.51" in dock, deck level.
heading=$(awk 'BEGIN { printf "%.9f", 46 + 28/60 + 28.51/3600 }')
step "A1 (stern) geometry at heading $heading deg"
"$astrodeck" geometry --sensor config/sensors/a1.yaml --heading "$heading"
step "A2 (port) geometry at heading $heading deg"
"$astrodeck" geometry --sensor config/sensors/a2.yaml --heading "$heading"

step "where the paper's first stars stand: Sirius and Procyon from the dock, 2013-03-15 13:00 UTC"
for hip in 32349 37279; do
  "$astrodeck" observe --hip "$hip" --utc 2013-03-15T13:00:00.000Z --lat 31.90 --lon 120.26 \
    --height 5 --pressure 1021.70 --temperature 11.10 --humidity 0.5
done

step "simulate the paper's dock night (A1 160 frames, A2 120 frames at 10 Hz) into out/paper-dock"
"$astrodeck" simulate config/scenarios/paper-dock.yaml --out "$here/out/paper-dock"
ls "$here/out/paper-dock" "$here/out/paper-dock/A1" | head -8
head -3 "$here/out/paper-dock/A1/frames.csv"

step "solve every A1 dock frame: identification (lost-in-space, then tracking) and attitude"
"$astrodeck" solve "$here/out/paper-dock/A1" --sensor config/sensors/a1.yaml --out "$here/out/paper-dock/A1-solve.csv"
head -4 "$here/out/paper-dock/A1-solve.csv"

step "DDS topics other systems subscribe to"
"$astrodeck" topics
printf '\ndemo finished\n'
