#!/usr/bin/env bash
# Makes the DDS Security files of one fleet (Fast DDS's built-in plugins: PKI-DH, Access-Permissions,
# AES-GCM-GMAC) with openssl. One CA serves as both the identity CA and the permissions CA (a
# fleet has one operator; split them by replacing permissions_ca.pem and re-signing).
#
#   make_keys.sh SCENARIO.yaml OUTDIR                  keys for the scenario's UAV ids
#   make_keys.sh --uavs N OUTDIR                       keys for UAVs 1..N
#   make_keys.sh --expired NAME OUTDIR                 OUTDIR/NAME: a UAV identity whose certificate
#                                                      has expired (NAME = uav<id>)
#   make_keys.sh --revoke NAME OUTDIR                  revokes NAME's certificate: OUTDIR/ca/crl.pem,
#                                                      copied into every participant's directory
#
# OUTDIR/ca/ holds the CA's key: keep it off the fleet. Every participant gets a directory of
# its own, OUTDIR/ground and OUTDIR/uav<id>, which is what `--security DIR` takes:
#   identity_ca.pem permissions_ca.pem cert.pem key.pem governance.p7s permissions.p7s [crl.pem]
# skein-ground --spawn passes each agent the directory beside its own (DIR/../uav<id>).
# The permission model (docs/security.md): only the ground station writes the mission, the
# reference, the obstacle map, the ticks and held states and plans; UAV i writes telemetry and plans only
# in its own partitions (skein-run-<run>.uav<i>) and its status only in skein-uav<i>.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v openssl >/dev/null || { echo "make_keys.sh: openssl is missing (apt-get install openssl)" >&2; exit 2; }

die() { echo "make_keys.sh: $*" >&2; exit 2; }
days=3650

# The CA's certificate and key, and its openssl ca database (for revocations).
make_ca() {
  local ca="$1/ca"
  [ -f "$ca/ca.pem" ] && return
  mkdir -p "$ca/newcerts"
  : > "$ca/index.txt"
  echo 1000 > "$ca/serial"
  echo 1000 > "$ca/crlnumber"
  openssl ecparam -name prime256v1 -genkey -noout -out "$ca/ca.key" 2>/dev/null
  openssl req -new -x509 -sha256 -key "$ca/ca.key" -out "$ca/ca.pem" -days "$days" \
    -subj "/O=Skein/CN=skein-fleet-ca" 2>/dev/null
  cat > "$ca/ca.cnf" <<CNF
[ ca ]
default_ca = skein
[ skein ]
dir = $ca
database = \$dir/index.txt
new_certs_dir = \$dir/newcerts
serial = \$dir/serial
crlnumber = \$dir/crlnumber
certificate = \$dir/ca.pem
private_key = \$dir/ca.key
default_md = sha256
default_crl_days = $days
default_days = $days
policy = anything
unique_subject = no
[ anything ]
organizationName = optional
commonName = supplied
CNF
}

# Signs a document S/MIME with the CA (what Access-Permissions verifies).
sign() {
  openssl smime -sign -in "$1" -text -out "$2" -signer "$3/ca/ca.pem" -inkey "$3/ca/ca.key" -outform SMIME 2>/dev/null
}

# $1 OUTDIR, $2 NAME (ground | uav<id>), $3 extra `openssl ca` arguments (validity).
make_identity() {
  local out="$1" name="$2" dir="$1/$2"
  shift 2
  mkdir -p "$dir"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  openssl req -new -sha256 -key "$dir/key.pem" -out "$dir/cert.csr" -subj "/O=Skein/CN=skein-$name" 2>/dev/null
  openssl ca -batch -config "$out/ca/ca.cnf" -in "$dir/cert.csr" -out "$dir/cert.pem" -notext "$@" 2>/dev/null \
    || die "openssl ca refused the certificate of $name"
  rm -f "$dir/cert.csr"
  cp "$out/ca/ca.pem" "$dir/identity_ca.pem"
  cp "$out/ca/ca.pem" "$dir/permissions_ca.pem"
  cp "$out/governance.p7s" "$dir/governance.p7s"
  [ -f "$out/ca/crl.pem" ] && cp "$out/ca/crl.pem" "$dir/crl.pem"
  local grant
  if [ "$name" = ground ]; then grant="$here/permissions_ground.xml.in"; else grant="$here/permissions_uav.xml.in"; fi
  sed -e "s/@NAME@/$name/g" -e "s/@UAV@/${name#uav}/g" \
      -e "s/@NOT_BEFORE@/$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)/" \
      -e "s/@NOT_AFTER@/$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)/" "$grant" > "$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s" "$out"
}

uav_ids_of() {  # the `- id: N` entries of the scenario's uavs list
  awk '/^uavs:/ {u=1; next} /^[^ #-]/ {u=0} u && match($0, /id: *[0-9]+/) {
         s = substr($0, RSTART, RLENGTH); sub(/id: */, "", s); print s }' "$1"
}

case "${1:-}" in
  --expired)
    [ $# -eq 3 ] || die "usage: make_keys.sh --expired uav<id> OUTDIR"
    [[ "$2" =~ ^uav[0-9]+$ ]] || die "--expired $2: expected uav<id>"
    [ -f "$3/ca/ca.pem" ] || die "$3/ca/ca.pem: no fleet there (make it first)"
    # Valid for one day, two days ago.
    make_identity "$3" "$2" -startdate "$(date -u -d '-2 days' +%Y%m%d%H%M%SZ)" \
      -enddate "$(date -u -d '-1 day' +%Y%m%d%H%M%SZ)"
    echo "make_keys.sh: $3/$2 holds an expired certificate"
    exit 0 ;;
  --revoke)
    [ $# -eq 3 ] || die "usage: make_keys.sh --revoke NAME OUTDIR"
    [ -f "$3/$2/cert.pem" ] || die "$3/$2/cert.pem: no such certificate"
    openssl ca -batch -config "$3/ca/ca.cnf" -revoke "$3/$2/cert.pem" 2>/dev/null || die "cannot revoke $3/$2"
    openssl ca -batch -config "$3/ca/ca.cnf" -gencrl -out "$3/ca/crl.pem" 2>/dev/null || die "cannot write the CRL"
    for d in "$3"/*/; do [ -f "$d/cert.pem" ] && cp "$3/ca/crl.pem" "$d/crl.pem"; done
    echo "make_keys.sh: revoked $2; $3/*/crl.pem updated"
    exit 0 ;;
esac

usage="usage: make_keys.sh SCENARIO.yaml OUTDIR | --uavs N OUTDIR (or --expired / --revoke, see the file)"
[ $# -eq 2 ] || [ $# -eq 3 ] || die "$usage"
uavs="" out="${!#}"
if [ "$1" = "--uavs" ]; then
  [ $# -eq 3 ] || die "$usage"
  [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "--uavs $2: expected a number of UAVs"
  uavs="$(seq 1 "$2")"
else
  [ $# -eq 2 ] || die "$usage"
  scenario="$1"
  [ -f "$scenario" ] || die "$scenario: no such scenario file"
  uavs="$(uav_ids_of "$scenario")"
  [ -n "$uavs" ] || die "$scenario: no \"- id: N\" entries under uavs:"
fi
mkdir -p "$out"
out="$(cd "$out" && pwd)"
make_ca "$out"
sign "$here/governance.xml" "$out/governance.p7s" "$out"
make_identity "$out" ground
for id in $uavs; do make_identity "$out" "uav$id"; done
echo "make_keys.sh: $out: CA (identity and permissions), ground, uav$(echo $uavs | sed 's/ /, uav/g')"
