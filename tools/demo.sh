#!/usr/bin/env bash
# The end-to-end demo. It grows as capabilities land; today it checks the bundled
# configuration, shows the geometry of both sensors at the paper's dock heading, places
# catalog stars through the full apparent-place chain with refraction, simulates the
# paper's dock night into frame folders, solves the A1 frames, calibrates both sensors from
# their folders (and A1 again at the paper's noise level), fuses both heads on an at-sea
# run from frame folders; then runs the whole system live over DDS (simulated cameras, two
# sensor services, fusion, each its own process, recorded by astrodeck record): dock
# calibration, the dock check and the at-sea run, and ends with the paper's numbers beside
# ours; and lists the DDS topics.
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

step "dock calibration of both sensors from their folders (the paper's Table 2, joint solve)"
"$astrodeck" calibrate "$here/out/paper-dock/A1" --sensor config/sensors/a1.yaml --summary-only \
  --out "$here/out/calibration-a1.yaml" --plot "$here/out/calibration-a1.svg" --frames-csv "$here/out/calibration-a1-frames.csv"
"$astrodeck" calibrate "$here/out/paper-dock/A2" --sensor config/sensors/a2.yaml --summary-only \
  --out "$here/out/calibration-a2.yaml" --frames-csv "$here/out/calibration-a2-frames.csv"
echo "true installation (scenario): A1 185.1093 / 39.3734 / -0.2262 deg, A2 274.9246 / 35.1031 / 0.0789 deg"

step "the same night at the paper's noise level (paper-dock-real: 3\" seeing, the heads moving in their mounts)"
"$astrodeck" simulate config/scenarios/paper-dock-real.yaml --out "$here/out/paper-dock-real" >/dev/null
"$astrodeck" calibrate "$here/out/paper-dock-real/A1" --sensor config/sensors/a1.yaml --summary-only \
  --out "$here/out/calibration-a1-real.yaml"
echo "per-frame std against the paper's Table 2 (A1 9.18 / 5.89 / 63.6\"); the sigma counts the"
echo "independent frames, not all of them, and says how long a session the targets need"

step "at sea: A1 and A2 exposing 50 ms apart on a rolling ship, with the ship's INS rates; both heads fused"
"$astrodeck" simulate config/scenarios/at-sea.yaml --frames 150 --out "$here/out/at-sea" >/dev/null
"$astrodeck" fuse --config config/fusion.yaml --input A1="$here/out/at-sea/A1" --input A2="$here/out/at-sea/A2" \
  --calibration A1="$here/out/calibration-a1.yaml" --calibration A2="$here/out/calibration-a2.yaml" \
  --rates "$here/out/at-sea/rates.csv" --out "$here/out/fused.csv" --plot "$here/out/fused.svg" \
  --alignment "$here/out/alignment.csv"
head -3 "$here/out/fused.csv"
echo "(out/fused.svg: the fused heading, pitch and roll beside each head alone)"

step "the calibration and sea-trial report (one self-contained HTML file): out/report.html"
for h in a1 a2; do
  "$astrodeck" solve "$here/out/at-sea/${h^^}" --sensor config/sensors/$h.yaml \
    --calibration "$here/out/calibration-$h.yaml" --out "$here/out/solve-sea-$h.csv"
done
"$astrodeck" report --calibration "$here/out/calibration-a1.yaml" --calibration "$here/out/calibration-a2.yaml" \
  --calibration-frames A1="$here/out/calibration-a1-frames.csv" --calibration-frames A2="$here/out/calibration-a2-frames.csv" \
  --solve A1="$here/out/solve-sea-a1.csv" --solve A2="$here/out/solve-sea-a2.csv" \
  --fused "$here/out/fused.csv" --alignment "$here/out/alignment.csv" \
  --snapshot A1="$here/out/at-sea/A1" --sensor A1=config/sensors/a1.yaml \
  --snapshot A2="$here/out/at-sea/A2" --sensor A2=config/sensors/a2.yaml --out "$here/out/report.html"

step "the whole system live: simulated cameras, two sensor services and fusion, each its own process over DDS, recorded"
"$here/tools/live_run.sh" "$build" "$here/out/live" config/scenarios/paper-dock.yaml config/scenarios/at-sea.yaml \
  config/site-at-sea.yaml 200
live="$here/out/live"

step "the paper's results beside ours"
"$build/bench/astrodeck_demo_table" config/scenarios/paper-dock.yaml config/scenarios/at-sea.yaml \
  "$live/dock-check.mcap" "$live/at-sea.mcap" "$live/calibration-a1.yaml" "$live/calibration-a2.yaml"
echo
echo "recordings (MCAP, open in Foxglove or replay with astrodeck replay): $live/dock-calibration.mcap,"
echo "  $live/dock-check.mcap, $live/at-sea.mcap"
echo "calibrations: $live/calibration-a1.yaml, $live/calibration-a2.yaml; service logs: $live/*.log"
echo "plots: $here/out/calibration-a1.svg (per-frame installation angles), $here/out/fused.svg (fused beside each head)"
echo "report: $here/out/report.html (open it in a browser: verdict, tables, plots, star fields)"

step "DDS topics other systems subscribe to"
"$astrodeck" topics
printf '\ndemo finished\n'
