#!/usr/bin/env bash
# Installs astrodeck on a ship computer at FHS paths, or into a staging root:
#
#   bash deploy/install.sh [--build DIR] [--root DIR] [--force-config]
#
#   /usr/local/bin/              astrodeck, astrodeck-sensor, astrodeck-fusion
#   /usr/local/share/astrodeck/  the navigation catalog
#   /usr/local/share/doc/astrodeck/  the docs the units point at
#   /etc/astrodeck/              sensors/, site.yaml, fusion.yaml, qos/, *.env (kept if present)
#   /etc/systemd/system/         astrodeck-sensor@.service, astrodeck-fusion.service,
#                                astrodeck-discovery.service (without multicast only)
#   /var/lib/astrodeck/          the calibrations (the services' StateDirectory)
#
# --build: the build folder (default build); --root: install below this folder instead of /
# (packaging, tests: no user is created and systemd is not told); --force-config: replace
# existing files under /etc/astrodeck (the previous ones are kept as FILE.old). Configuration
# an operator has edited is never overwritten otherwise: the new one is put beside it as
# FILE.dist. Then, on a real root: `systemctl enable --now astrodeck-sensor@A1` (and A2 on its
# computer, astrodeck-fusion on the fusion computer).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
root=""
force_config=0
usage() { sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build) [ $# -ge 2 ] || usage; build="$2"; shift 2 ;;
    --root) [ $# -ge 2 ] || usage; root="$2"; shift 2 ;;
    --force-config) force_config=1; shift ;;
    -h|--help) usage ;;
    *) echo "install.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
if [ -n "$root" ]; then
  mkdir -p "$root"
  root="$(cd "$root" && pwd)"
fi
log() { printf '[install] %s\n' "$*" >&2; }

binaries=("$build/services/cli/astrodeck" "$build/services/sensor/astrodeck-sensor" "$build/services/fusion/astrodeck-fusion")
for b in "${binaries[@]}"; do
  [ -x "$b" ] || { echo "install.sh: $b is missing: build first (bash tools/setup.sh build), or give --build DIR" >&2; exit 1; }
done
if [ -z "$root" ] && [ "$(id -u)" -ne 0 ]; then
  echo "install.sh: installing into / needs root (or use --root DIR to stage)" >&2
  exit 1
fi

install -d -m 0755 "$root/usr/local/bin" "$root/usr/local/share/astrodeck" "$root/usr/local/share/doc/astrodeck" \
  "$root/etc/astrodeck/sensors" "$root/etc/astrodeck/qos" "$root/etc/systemd/system"
for b in "${binaries[@]}"; do install -m 0755 "$b" "$root/usr/local/bin/"; done
install -m 0644 "$here/data/hipparcos_nav_v75.csv" "$root/usr/local/share/astrodeck/"
install -m 0644 "$here"/docs/*.md "$root/usr/local/share/doc/astrodeck/"
install -m 0644 "$here"/deploy/systemd/astrodeck-sensor@.service "$here"/deploy/systemd/astrodeck-fusion.service \
  "$here"/deploy/systemd/astrodeck-discovery.service \
  "$root/etc/systemd/system/"

# Configuration: kept when present (an operator's edits), the new one beside it as .dist.
config() {  # SOURCE TARGET
  local source="$1" target="$root$2"
  if [ -e "$target" ] && ! cmp -s "$source" "$target"; then
    if [ "$force_config" -eq 1 ]; then
      cp -p "$target" "$target.old"
      install -m 0644 "$source" "$target"
      log "replaced $2 (previous kept as $2.old)"
    else
      install -m 0644 "$source" "$target.dist"
      log "kept $2 (edited here); the new one is $2.dist"
    fi
  else
    install -m 0644 "$source" "$target"
  fi
}
for s in "$here"/config/sensors/*.yaml; do config "$s" "/etc/astrodeck/sensors/$(basename "$s")"; done
config "$here/config/site.yaml" /etc/astrodeck/site.yaml
config "$here/config/fusion.yaml" /etc/astrodeck/fusion.yaml
config "$here/config/qos/astrodeck_qos.xml" /etc/astrodeck/qos/astrodeck_qos.xml
for e in "$here"/deploy/env/*.env; do config "$e" "/etc/astrodeck/$(basename "$e")"; done

if [ -z "$root" ]; then
  if ! id astrodeck >/dev/null 2>&1; then
    useradd --system --user-group --home-dir /var/lib/astrodeck --no-create-home --shell /usr/sbin/nologin astrodeck
    log "created the system user astrodeck"
  fi
  install -d -m 0750 -o astrodeck -g astrodeck /var/lib/astrodeck
  command -v systemctl >/dev/null && systemctl daemon-reload || true
  log "installed; start a head with: systemctl enable --now astrodeck-sensor@A1"
else
  install -d -m 0750 "$root/var/lib/astrodeck"
  log "staged into $root (no user created, systemd not told)"
fi
