#!/usr/bin/env bash
# deploy/install.sh into a staging root, then the installed units checked by
# systemd-analyze verify (against the host's own systemd units for the targets they need),
# the installed binary checking the installed configuration, and an operator's edit kept.
#   test_deploy.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1"; build="$2"
t="$(mktemp -d)"; trap 'rm -rf "$t"' EXIT
root="$t/root"
fail() { echo "FAIL: $*" >&2; exit 1; }

bash "$src/deploy/install.sh" --build "$build" --root "$root" 2> "$t/install.err" || { cat "$t/install.err"; fail "install"; }
for f in usr/local/bin/astrodeck usr/local/bin/astrodeck-sensor usr/local/bin/astrodeck-fusion; do
  [ -x "$root/$f" ] || fail "$f not installed executable"
done
for f in usr/local/share/astrodeck/hipparcos_nav_v75.csv usr/local/share/doc/astrodeck/services.md \
         etc/astrodeck/sensors/a1.yaml etc/astrodeck/sensors/a2.yaml etc/astrodeck/site.yaml etc/astrodeck/fusion.yaml \
         etc/astrodeck/qos/astrodeck_qos.xml etc/astrodeck/astrodeck.env etc/astrodeck/sensor-A1.env \
         etc/astrodeck/sensor-A2.env etc/astrodeck/fusion.env etc/systemd/system/astrodeck-sensor@.service \
         etc/systemd/system/astrodeck-fusion.service etc/systemd/system/astrodeck-discovery.service; do
  [ -f "$root/$f" ] || fail "$f not installed"
done
[ -d "$root/var/lib/astrodeck" ] || fail "var/lib/astrodeck missing"
echo "installed: $(find "$root" -type f | wc -l) files"

# The installed binary accepts the installed configuration.
"$root/usr/local/bin/astrodeck" config check "$root/etc/astrodeck/sensors/a1.yaml" "$root/etc/astrodeck/sensors/a2.yaml" \
  "$root/etc/astrodeck/site.yaml" "$root/etc/astrodeck/fusion.yaml" > "$t/check.out" 2>&1 || { cat "$t/check.out"; fail "config check"; }
# Every path the env files name exists in the staged tree (the units pass them on).
for v in $(grep -h '^[A-Z_]*=/' "$root"/etc/astrodeck/*.env | cut -d= -f2); do
  case "$v" in /var/cache/*) continue ;; esac  # created by systemd (CacheDirectory)
  [ -e "$root$v" ] || fail "an env file names $v, not installed"
done

# systemd-analyze verify: the units parse, every directive is known, the binaries exist.
mkdir -p "$root/usr/lib/systemd"
cp -r /lib/systemd/system "$root/usr/lib/systemd/"
# The discovery server's binary comes from Debian's fastdds-tools, not from install.sh.
install -D -m 0755 /usr/bin/fast-discovery-server "$root/usr/bin/fast-discovery-server"
(cd "$t" && systemd-analyze verify --root="$root" astrodeck-sensor@A1.service astrodeck-sensor@A2.service \
  astrodeck-fusion.service astrodeck-discovery.service) > "$t/verify.out" 2>&1 || { cat "$t/verify.out"; fail "systemd-analyze verify"; }
if [ -s "$t/verify.out" ]; then cat "$t/verify.out"; fail "systemd-analyze verify printed warnings"; fi
echo "systemd-analyze verify: 3 units clean"

# An operator's edit survives a reinstall; --force-config replaces it and keeps it as .old.
echo "# edited on board" >> "$root/etc/astrodeck/site.yaml"
bash "$src/deploy/install.sh" --build "$build" --root "$root" 2> "$t/again.err"
grep -q "edited on board" "$root/etc/astrodeck/site.yaml" || fail "reinstall overwrote an edited config"
[ -f "$root/etc/astrodeck/site.yaml.dist" ] || fail "no .dist beside the edited config"
grep -q "kept /etc/astrodeck/site.yaml" "$t/again.err" || fail "reinstall did not say it kept the edit"
bash "$src/deploy/install.sh" --build "$build" --root "$root" --force-config 2> /dev/null
grep -q "edited on board" "$root/etc/astrodeck/site.yaml.old" || fail "--force-config lost the edited config"
cmp -s "$src/config/site.yaml" "$root/etc/astrodeck/site.yaml" || fail "--force-config did not replace it"

# Bad use is named.
if bash "$src/deploy/install.sh" --bogus 2> "$t/bad.err"; then fail "an unknown argument was accepted"; fi
grep -q "unknown argument '--bogus'" "$t/bad.err" || fail "the unknown argument is not named"
if bash "$src/deploy/install.sh" --build "$t/nothing" --root "$root" 2> "$t/nobuild.err"; then fail "a missing build was accepted"; fi
grep -q "is missing: build first" "$t/nobuild.err" || fail "a missing build is not explained"
echo "PASS"
