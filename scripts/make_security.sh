#!/usr/bin/env bash
# Makes the DDS Security files of a coop-dds run with Debian's openssl: an identity CA and a
# permissions CA, one identity (certificate and key) and one signed permissions document per
# participant (simulator, agent_1 .. agent_N, recorder), and the signed governance document.
# The profile sets `secure` and `secure_udp` (profiles/coop.xml) read them from the folder given
# to --security-dir (or COOP_SECURITY_DIR). See docs/security.md.
#
# usage: scripts/make_security.sh [--out DIR] [--agents N] [--days D] [--topic-prefix P]
set -euo pipefail

prog=make_security.sh
out="${XDG_CACHE_HOME:-$HOME/.cache}/coop-dds/security"
agents=8
days=365
prefix=coop

fail() {
  echo "$prog: error: $*" >&2
  exit 2
}
usage() {
  sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
  cat <<EOF

  --out DIR         folder to make (default: $out); keep it outside git
  --agents N        agents 1 .. N get an identity (1 .. 24, the IDL's MAX_AGENTS; default $agents)
  --days D          validity of every certificate and permission [days] (1 .. 36500, default $days)
  --topic-prefix P  the runs' --topic-prefix (default $prefix): governance and permissions name
                    P/... topics only
EOF
}

while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --agents) agents="${2:?--agents needs a number}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --topic-prefix) prefix="${2:?--topic-prefix needs a name}"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) fail "unknown argument '$1' (see --help)" ;;
  esac
done
[[ "$agents" =~ ^[0-9]+$ ]] && [ "$agents" -ge 1 ] && [ "$agents" -le 24 ] ||
  fail "--agents $agents: expected a whole number in 1 .. 24 (the most agents a run can have)"
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] && [ "$days" -le 36500 ] ||
  fail "--days $days: expected a whole number in 1 .. 36500"
# Topic names in the documents are fnmatch patterns: keep the prefix literal.
[[ "$prefix" =~ ^[A-Za-z0-9_][A-Za-z0-9_/-]*$ ]] ||
  fail "--topic-prefix '$prefix': expected letters, digits, '_', '-' and '/' only"
command -v openssl >/dev/null || fail "openssl not found (apt-get install openssl)"

mkdir -p "$out/private"
chmod 700 "$out/private"
export OPENSSL_CONF=/dev/null # the system's config must not change what is made
quiet() { "$@" >/dev/null 2>&1 || fail "openssl failed: $*"; }

# ECDSA on prime256v1 with SHA-256: one of the two signature algorithms Fast DDS 2.9's PKI-DH
# accepts (the other is RSA with SHA-256), and the smaller and faster of the two.
new_key() { quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1"; }

# A self-signed CA: $1 file stem, $2 common name, $3 key usage. The permissions CA signs the
# documents itself: S/MIME verification (OpenSSL's, in Fast DDS) wants digitalSignature on it.
make_ca() {
  new_key "$out/private/$1_key.pem"
  quiet openssl req -x509 -new -sha256 -key "$out/private/$1_key.pem" -days "$days" \
    -subj "/O=coop-dds/CN=$2" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,$3" -out "$out/$1.pem"
}

# The subject in the RFC 2253 form (last name first) that Fast DDS compares with <subject_name>.
subject_of() { openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'; }

# $1 participant name: its key and a certificate signed by the identity CA.
make_identity() {
  local dir="$out/$1"
  mkdir -p "$dir"
  new_key "$dir/key.pem"
  chmod 600 "$dir/key.pem"
  quiet openssl req -new -sha256 -key "$dir/key.pem" -subj "/O=coop-dds/CN=$1" -out "$dir/cert.csr"
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' \
    >"$dir/cert.ext"
  quiet openssl x509 -req -sha256 -in "$dir/cert.csr" -CA "$out/identity_ca.pem" \
    -CAkey "$out/private/identity_ca_key.pem" -CAcreateserial -CAserial "$out/private/serial" \
    -days "$days" -extfile "$dir/cert.ext" -out "$dir/cert.pem"
  rm -f "$dir/cert.csr" "$dir/cert.ext"
}

# S/MIME signature by the permissions CA, the form Fast DDS verifies (clear text inside).
sign() { quiet openssl smime -sign -text -in "$1" -out "$2" -signer "$out/permissions_ca.pem" \
  -inkey "$out/private/permissions_ca_key.pem"; }

# Every topic of the run (P/*, which in fnmatch also spans '/'): encrypted payload and
# submessages, discovery and liveliness protected, read and write access controlled. Only
# authenticated participants join the domain. Element order is the schema's: Fast DDS 2.9
# parses it in that order.
write_governance() {
  cat >"$out/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>$prefix/*</topic_expression>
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
EOF
  sign "$out/governance.xml" "$out/governance.p7s"
}

topics_xml() {
  for t in "$@"; do printf '            <topic>%s</topic>\n' "$prefix/$t"; done
}

# $1 participant name, $2 topics it publishes (space separated), $3 topics it subscribes to.
write_permissions() {
  local dir="$out/$1" not_before not_after
  # A day early: Fast DDS reads these times in the host's time zone, not in UTC.
  not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
  not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
  # shellcheck disable=SC2086 # the topic lists are meant to split
  cat >"$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>$(subject_of "$dir/cert.pem")</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
$(topics_xml $2)
          </topics>
        </publish>
        <subscribe>
          <topics>
$(topics_xml $3)
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

per_agent() { # $1 kind: "agent_1/$1 agent_2/$1 ..."
  local list=""
  for ((i = 1; i <= agents; ++i)); do list+=" agent_$i/$1"; done
  echo "$list"
}

make_ca identity_ca "coop-dds identity CA" "keyCertSign,cRLSign"
make_ca permissions_ca "coop-dds permissions CA" "digitalSignature,keyCertSign,cRLSign"
write_governance

make_identity simulator
write_permissions simulator \
  "$(per_agent state) $(per_agent external_wrench) object/desired object/state plant/status" \
  "$(per_agent command) ready recorder/progress"

make_identity recorder
# The recorder writes only the lockstep handshake: its readiness and how far it has recorded.
write_permissions recorder "ready recorder/progress" \
  "plant/status $(per_agent state) $(per_agent reference) $(per_agent command)"

for ((i = 1; i <= agents; ++i)); do
  make_identity "agent_$i"
  # Every other agent's reference, not only the scenario graph's neighbours: in real time each
  # agent reads them all to find a lost agent (docs/faults.md), the graph is a scenario choice
  # and one set of files serves them all; reading a reference moves no arm.
  others=""
  for ((j = 1; j <= agents; ++j)); do [ "$j" -ne "$i" ] && others+=" agent_$j/reference"; done
  write_permissions "agent_$i" "agent_$i/command agent_$i/reference ready" \
    "agent_$i/state agent_$i/external_wrench object/desired$others"
done

echo "$prog: made in $out (valid $days days, topics $prefix/*):"
echo "  identity CA     $out/identity_ca.pem"
echo "  permissions CA  $out/permissions_ca.pem"
echo "  governance      $out/governance.p7s (from governance.xml)"
for name in simulator recorder $(seq -f 'agent_%g' 1 "$agents"); do
  echo "  $(printf '%-15s' "$name") $out/$name/{cert.pem,key.pem,permissions.p7s}"
done
echo "  CA keys         $out/private/ (keep them to add identities; not read by a run)"
