#!/usr/bin/env bash
# Creates astrodeck's DDS Security material with openssl (the builtin PKI-DH, Access-Permissions
# and AES-GCM-GMAC plugins of Fast DDS 2.9.1):
#
#   bash deploy/security/make_security.sh OUT_DIR [--days N] [--domains A-B] [--with-player]
#
#   OUT_DIR/identity_ca.pem, identity_ca.key        the identity CA (ECDSA P-256, self-signed)
#   OUT_DIR/permissions_ca.pem, permissions_ca.key  the permissions CA: a separate CA, never the
#                                                   same as the identity CA (Debian's 2.9.1 lacks
#                                                   the fix for CVE-2023-24010)
#   OUT_DIR/<identity>/cert.pem, key.pem            one ECDSA P-256 certificate per identity,
#                                                   signed by the identity CA
#   OUT_DIR/governance.xml, governance.p7s          the domain rules, signed by the permissions CA
#   OUT_DIR/permissions.xml, permissions.p7s        every identity's grant, signed likewise
#
# Identities: camera (the ship's inputs: cameras or the simulator, position, weather, gyro,
# the Earth orientation server), sensor-A1, sensor-A2, fusion, operator
# (astrodeck calibration ...), consumer (a radar or antenna system). What each may publish and
# subscribe: docs/security.md. --days: validity of certificates and grants (default 365);
# --domains: the DDS domains the grants cover (default 0-230); --with-player: one more
# identity, player, that may publish every head's inputs and outputs (astrodeck replay of a
# recording into a secure system: for tests and shore-side analysis, never on a ship host). Keep the CA keys off the ship
# computers: each host needs the two CA certificates, the signed documents and its own
# identity's cert.pem and key.pem only.
set -euo pipefail
usage() { sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 1 ] || usage
out="$1"; shift
days=365
domains="0-230"
with_player=0
while [ $# -gt 0 ]; do
  case "$1" in
    --days) [ $# -ge 2 ] || usage; days="$2"; shift 2 ;;
    --domains) [ $# -ge 2 ] || usage; domains="$2"; shift 2 ;;
    --with-player) with_player=1; shift ;;
    -h|--help) usage ;;
    *) echo "make_security.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$days" in ''|*[!0-9]*) echo "make_security.sh: --days: a whole number of days >= 1, not '$days'" >&2; exit 2 ;; esac
[ "$days" -ge 1 ] || { echo "make_security.sh: --days: at least 1" >&2; exit 2; }
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "make_security.sh: --domains: MIN-MAX, e.g. 0-230, not '$domains'" >&2; exit 2; }
domain_min="${BASH_REMATCH[1]}"; domain_max="${BASH_REMATCH[2]}"
command -v openssl >/dev/null || { echo "make_security.sh: openssl is missing (Debian package openssl)" >&2; exit 1; }
mkdir -p "$out"
cd "$out"
umask 077   # private keys readable by their owner only

# The permissions CA signs the documents itself (S/MIME): its key usage must allow digital
# signatures, or the signature fails to verify ("unsuitable certificate purpose").
ca() {  # NAME CN
  openssl ecparam -name prime256v1 -genkey -noout -out "$1.key" 2>/dev/null
  openssl req -x509 -new -key "$1.key" -sha256 -days "$days" -subj "/C=CN/O=astrodeck/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$1.pem"
}
ca identity_ca "astrodeck identity CA"
ca permissions_ca "astrodeck permissions CA"

identities=(camera sensor-A1 sensor-A2 fusion operator consumer recorder)
[ "$with_player" -eq 0 ] || identities+=(player)
for id in "${identities[@]}"; do
  mkdir -p "$id"
  openssl ecparam -name prime256v1 -genkey -noout -out "$id/key.pem" 2>/dev/null
  openssl req -new -key "$id/key.pem" -subj "/C=CN/O=astrodeck/CN=$id" -out "$id/req.csr"
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' > "$id/ext.cnf"
  openssl x509 -req -in "$id/req.csr" -CA identity_ca.pem -CAkey identity_ca.key -CAcreateserial -sha256 \
    -days "$days" -extfile "$id/ext.cnf" -out "$id/cert.pem" 2>/dev/null
  rm -f "$id/req.csr" "$id/ext.cnf"
done
rm -f identity_ca.srl
chmod 0644 identity_ca.pem permissions_ca.pem ./*/cert.pem

# Governance: no unauthenticated participant joins; discovery, liveliness and every topic's
# data are encrypted (AES-GCM); read and write access is checked per topic.
cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$domain_min</min><max>$domain_max</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML

# Permissions: what each identity may publish and subscribe (everything else is denied).
# block publish|subscribe PARTITIONS TOPICS...: one rule element; PARTITIONS is a
# comma-separated list of partition patterns, "any" for every partition and the default one.
# A topic is "astrodeck/<name>"; a head's own topics are "<head>/<name>" (astrodeck/A1/...),
# and "*/<name>" is every head's.
block() {
  local kind="$1" partitions="$2"; shift 2
  printf '          <%s>\n            <topics>\n' "$kind"
  for name in "$@"; do printf '              <topic>astrodeck/%s</topic>\n' "$name"; done
  printf '            </topics>\n            <partitions>'
  if [ "$partitions" = any ]; then
    printf '<partition>*</partition><partition></partition>'
  else
    local IFS=,
    for p in $partitions; do printf '<partition>%s</partition>' "$p"; done
  fi
  printf '</partitions>\n          </%s>\n' "$kind"
}
not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
# grant IDENTITY, then its blocks on stdin.
grant() {
  local id="$1" subject
  subject=$(openssl x509 -in "$id/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  printf '    <grant name="%s">\n      <subject_name>%s</subject_name>\n' "$id" "$subject"
  printf '      <validity><not_before>%s</not_before><not_after>%s</not_after></validity>\n' "$not_before" "$not_after"
  printf '        <allow_rule>\n          <domains><id_range><min>%s</min><max>%s</max></id_range></domains>\n' "$domain_min" "$domain_max"
  cat
  printf '        </allow_rule>\n      <default>DENY</default>\n    </grant>\n'
}
# A head's outputs are its own topics, astrodeck/A1/star_observations and so on (per-head
# topic families, topics.hpp): A2's identity cannot speak for A1. Fast DDS checks a grant's
# topic names (locally when a writer is created, remotely at matching); it does not check
# partitions, so the raw images' partition grant (sensor/A1) routes but does not enforce.
head_topics=(star_observations sensor_attitude installation_calibration calibration_candidate)
every_head_topics=("${head_topics[@]/#/*/}")
sensor_grant() {  # HEAD
  {
    block publish any "${head_topics[@]/#/$1/}" service_status
    block subscribe "sensor/$1" raw_image
    block subscribe any ship_position weather reference_attitude calibration_command earth_orientation
  } | grant "sensor-$1"
}
{
  printf '<?xml version="1.0" encoding="UTF-8"?>\n<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"\n'
  printf '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">\n  <permissions>\n'
  block publish any raw_image ship_position weather reference_attitude angular_rate earth_orientation | grant camera
  sensor_grant A1
  sensor_grant A2
  { block publish any ship_attitude radar_mount_attitude head_alignment service_status
    block subscribe any "${every_head_topics[@]}" service_status angular_rate; } | grant fusion
  { block publish any calibration_command
    block subscribe any "${every_head_topics[@]}" service_status ship_attitude radar_mount_attitude head_alignment; } | grant operator
  block subscribe any ship_attitude radar_mount_attitude service_status | grant consumer
  # astrodeck record: reads every topic (raw images of every head's partition too), writes none.
  block subscribe any "${every_head_topics[@]}" raw_image ship_attitude radar_mount_attitude ship_position weather \
    reference_attitude service_status calibration_command head_alignment angular_rate earth_orientation | grant recorder
  if [ "$with_player" -eq 1 ]; then
    { block publish any "${every_head_topics[@]}" angular_rate ship_position weather reference_attitude raw_image
      block subscribe any "${every_head_topics[@]}" service_status ship_attitude; } | grant player
  fi
  printf '  </permissions>\n</dds>\n'
} > permissions.xml

sign() { openssl smime -sign -in "$1.xml" -text -out "$1.p7s" -signer permissions_ca.pem -inkey permissions_ca.key; }
sign governance
sign permissions
chmod 0644 governance.xml governance.p7s permissions.xml permissions.p7s
echo "make_security.sh: $out: 2 CAs, ${#identities[@]} identities (${identities[*]}), governance and permissions signed; valid $days days, domains $domains"
