#!/usr/bin/env bash
# Test helper: a copy of a scripts/make_security.sh folder in which one participant's
# certificate is signed by the right identity CA but expired a year ago (openssl ca, the one
# openssl 3.0 command that takes a start and end date).
#
# usage: make_expired_identity.sh SECURITY_DIR NAME OUT_DIR
set -euo pipefail
src="$1" name="$2" out="$3"
export OPENSSL_CONF=/dev/null
mkdir -p "$out/$name" "$out/ca_db"
cp "$src"/identity_ca.pem "$src"/permissions_ca.pem "$src"/governance.p7s "$out/"
cp "$src/$name/key.pem" "$src/$name/permissions.p7s" "$out/$name/"
: >"$out/ca_db/index.txt"
echo 01 >"$out/ca_db/serial"
cat >"$out/ca_db/ca.cnf" <<EOF
[ca]
default_ca = expired
[expired]
database = $out/ca_db/index.txt
new_certs_dir = $out/ca_db
serial = $out/ca_db/serial
default_md = sha256
policy = any
preserve = yes
[any]
organizationName = supplied
commonName = supplied
EOF
openssl req -new -sha256 -key "$out/$name/key.pem" -subj "/O=coop-dds/CN=$name" \
  -out "$out/ca_db/$name.csr" 2>/dev/null
openssl ca -batch -notext -config "$out/ca_db/ca.cnf" -cert "$src/identity_ca.pem" \
  -keyfile "$src/private/identity_ca_key.pem" -in "$out/ca_db/$name.csr" \
  -startdate "$(date -u -d '-2 years' +%Y%m%d%H%M%SZ)" \
  -enddate "$(date -u -d '-1 year' +%Y%m%d%H%M%SZ)" -out "$out/$name/cert.pem" 2>/dev/null
