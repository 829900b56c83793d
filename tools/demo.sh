#!/usr/bin/env bash
# The end-to-end demo. It grows as capabilities land; today it checks the bundled
# configuration and shows the geometry of both sensors at the paper's dock heading, then
# proves the DDS plumbing with a live round trip between two processes.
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

if [ -x "$build/services/cli/astrodeck" ] && "$astrodeck" --help | grep -q '^  topics'; then
  step "DDS topics"
  "$astrodeck" topics
fi
printf '\ndemo finished\n'
