#!/usr/bin/env bash
# Creates a demo DDS Security setup for parasim (docs/security.md): two certificate authorities,
# the identities of a server and of clients in three roles, and the signed governance and
# permissions documents Fast DDS' builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) read.
# For trying security out and for the tests: the private keys of both CAs sit next to what they
# signed, unencrypted. A facility keeps its CA keys elsewhere and issues identities its own way.
#
#   scripts/make-security-demo.sh [--force] DIR
#
# Every identity gets a folder DIR/<name> that holds everything its participant needs, under the
# names `--security-dir DIR/<name>` reads (parasim-server, parasim-ctl, parasim-monitor):
#   identity_ca.pem  cert.pem  key.pem  permissions_ca.pem  governance.p7s  permissions.p7s
#   [identity_crl.pem]
#   server    the parasim server: publishes the streams and replies, reads commands
#   operator  may command every session and read everything
#   monitor   may only read: its permissions grant no command writer (nor reply reader)
#   hil       may command and read like an operator; the server itself lets it command only the
#             sessions it created (the OU of its certificate subject names the role)
# and, for the tests, identities that must be refused:
#   foreign   a certificate from another identity CA (its folder trusts that CA; its permissions
#             are signed by the real permissions CA, so only its identity is wrong)
#   expired   a certificate of the real CA whose validity ended in 2021
#   revoked   a valid certificate of the real CA, listed in identity_crl.pem (its own folder has
#             no CRL, so it starts; a peer with the CRL refuses it)
# DIR/ca holds the CAs' keys, the CA database and the unsigned XML documents.
#
# Idempotent: a DIR that holds a complete set made by this version of the script is left as it is
# (its certificates stay valid for 10 years); --force makes a new one. Needs only openssl; no
# network; about a second.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//' >&2
  exit 2
}

force=0
if [ "${1:-}" = "--force" ]; then
  force=1
  shift
fi
[ $# -eq 1 ] || usage
case $1 in -*) usage ;; esac
command -v openssl >/dev/null || {
  echo "make-security-demo: openssl is needed (Debian: apt-get install openssl)" >&2
  exit 1
}

mkdir -p "$1"
out=$(cd "$1" && pwd)
identities=(server operator monitor hil foreign expired revoked)
# .complete holds the hash of the script that made the set: a set made by another version of
# this script is made anew.
stamp=$(sha256sum "$0" | cut -d' ' -f1)
if [ "$force" -eq 0 ] && [ "$(cat "$out/.complete" 2>/dev/null)" = "$stamp" ]; then
  echo "make-security-demo: $out is complete already (--force makes a new one)"
  exit 0
fi
rm -rf "$out/ca" "$out/.complete"
for name in "${identities[@]}"; do rm -rf "${out:?}/$name"; done

ca=$out/ca
mkdir -p "$ca/newcerts" "$ca/csr"
: >"$ca/index.txt"
echo 1000 >"$ca/serial"
echo 1000 >"$ca/crlnumber"
umask 077  # keys readable by their owner only

# Subjects without a country: openssl would encode C as PrintableString and every other attribute
# as UTF8String (string_mask utf8only below); parasim-server rebuilds a subject from its text
# that way to check it against the participant's GUID (docs/security.md, "Roles").
org="parasim demo"
subject_of() { echo "/O=$org/OU=$1/CN=$2"; }

cat >"$ca/openssl.cnf" <<EOF
# The demo identity CA (openssl ca) and the requests of every certificate.
[ ca ]
default_ca = identity_ca

[ identity_ca ]
dir = $ca
database = \$dir/index.txt
new_certs_dir = \$dir/newcerts
serial = \$dir/serial
crlnumber = \$dir/crlnumber
certificate = \$dir/identity_ca.pem
private_key = \$dir/identity_ca.key
default_md = sha256
default_days = 3650
default_crl_days = 3650
policy = any_subject
preserve = yes
unique_subject = no
copy_extensions = none
x509_extensions = identity

[ any_subject ]
organizationName = optional
organizationalUnitName = optional
commonName = supplied

[ identity ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid, issuer

[ ca_cert ]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign
subjectKeyIdentifier = hash

# The permissions CA signs documents itself (S/MIME), as Fast DDS' examples do: the signature
# check wants digitalSignature among its key usages.
[ permissions_ca_cert ]
basicConstraints = critical, CA:TRUE
keyUsage = critical, digitalSignature, keyCertSign, cRLSign
subjectKeyIdentifier = hash

[ req ]
distinguished_name = empty
string_mask = utf8only
prompt = no

[ empty ]
EOF

ossl() { openssl "$@" 2>"$ca/openssl.err" || { cat "$ca/openssl.err" >&2; exit 1; }; }
new_key() { ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1"; }
# A self-signed CA certificate: new_ca KEY CERT SUBJECT EXTENSIONS
new_ca() {
  new_key "$1"
  ossl req -config "$ca/openssl.cnf" -new -x509 -key "$1" -subj "$3" -sha256 -days 3650 \
    -extensions "$4" -out "$2"
}

new_ca "$ca/identity_ca.key" "$ca/identity_ca.pem" "/O=$org/CN=parasim demo identity CA" ca_cert
new_ca "$ca/permissions_ca.key" "$ca/permissions_ca.pem" \
  "/O=$org/CN=parasim demo permissions CA" permissions_ca_cert
new_ca "$ca/foreign_ca.key" "$ca/foreign_ca.pem" "/O=another facility/CN=foreign identity CA" \
  ca_cert

# issue NAME ROLE [openssl ca options]: key and certificate of DIR/NAME from the demo identity CA.
issue() {
  local name=$1 role=$2
  shift 2
  mkdir -p "$out/$name"
  new_key "$out/$name/key.pem"
  ossl req -config "$ca/openssl.cnf" -new -key "$out/$name/key.pem" \
    -subj "$(subject_of "$role" "$name")" -out "$ca/csr/$name.csr"
  ossl ca -config "$ca/openssl.cnf" -batch -notext -in "$ca/csr/$name.csr" \
    -out "$out/$name/cert.pem" "$@"
}

issue server server
issue operator operator
issue monitor monitor
issue hil hil
issue revoked operator
issue expired operator -startdate 20200101000000Z -enddate 20210101000000Z
# The foreign identity: signed by the other CA.
mkdir -p "$out/foreign"
new_key "$out/foreign/key.pem"
ossl req -config "$ca/openssl.cnf" -new -key "$out/foreign/key.pem" \
  -subj "$(subject_of operator foreign)" -out "$ca/csr/foreign.csr"
ossl x509 -req -in "$ca/csr/foreign.csr" -CA "$ca/foreign_ca.pem" -CAkey "$ca/foreign_ca.key" \
  -set_serial 1 -days 3650 -sha256 -extfile "$ca/openssl.cnf" -extensions identity \
  -out "$out/foreign/cert.pem"

# Revocation: Fast DDS 2.9's PKI-DH reads a CRL (dds.sec.auth.builtin.PKI-DH.identity_crl) once,
# when the participant is created, and checks it in each handshake.
ossl ca -config "$ca/openssl.cnf" -revoke "$out/revoked/cert.pem" -crl_reason keyCompromise
ossl ca -config "$ca/openssl.cnf" -gencrl -out "$ca/identity_crl.pem"

# The governance document: one rule for domains 0-230 (the tests use many; Cyclone DDS refuses a
# document that names a domain above 230, so the demo's stay parseable by it). Nobody without a
# certificate of the identity CA and permissions of the permissions CA joins; discovery and
# liveliness are encrypted; every parasim topic has read and write access control, and its
# data and submessages are encrypted (AES-GCM). RTPS protection stays off: it would encrypt each
# message a second time.
topic_rule() {
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
EOF
}
cat >"$ca/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds>
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>230</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
$(topic_rule 'parasim_*')
$(topic_rule '*')
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

# The permissions of one identity. The topics are parasim's (server/transport/topics.h); the
# partitions are its key space, parasim/<server_id>[/<session_id>] (common/key_expr.h), which
# Fast DDS matches as fnmatch patterns, and "parasim" itself: a reader of parasim/<id>/** asks for
# that one too (ReaderPartitions), and access control wants every partition of an entity allowed.
streams="parasim_state parasim_state_frame parasim_events parasim_session_info parasim_server_info parasim_server_health parasim_sensors parasim_campaign_progress"
criteria() {  # criteria publish|subscribe TOPIC...
  local kind=$1
  shift
  echo "        <$kind>"
  echo "          <topics>"
  for t in "$@"; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
  echo "          <partitions>"
  echo "            <partition>parasim</partition>"
  echo "            <partition>parasim/*</partition>"
  echo "          </partitions>"
  echo "        </$kind>"
}
permissions() {  # permissions NAME: DIR/ca/NAME.permissions.xml
  local name=$1 subject
  subject=$(openssl x509 -in "$out/$name/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds>
  <permissions>
    <grant name="$name">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>2020-01-01T00:00:00</not_before>
        <not_after>$(date -u -d '+10 years' +%Y-%m-%dT%H:%M:%S)</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>230</max></id_range>
        </domains>
EOF
    case $name in
      server)
        # shellcheck disable=SC2086
        criteria publish $streams parasim_reply
        criteria subscribe parasim_command
        ;;
      monitor)
        # shellcheck disable=SC2086
        criteria subscribe $streams
        ;;
      *)  # operator, hil and the identities that must be refused: all a commanding client needs
        criteria publish parasim_command
        # shellcheck disable=SC2086
        criteria subscribe $streams parasim_reply
        ;;
    esac
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$ca/$name.permissions.xml"
}

sign() {  # sign XML P7S: S/MIME with the permissions CA, as Fast DDS reads it
  ossl smime -sign -in "$1" -text -out "$2" -signer "$ca/permissions_ca.pem" \
    -inkey "$ca/permissions_ca.key"
}
sign "$ca/governance.xml" "$ca/governance.p7s"

for name in "${identities[@]}"; do
  permissions "$name"
  sign "$ca/$name.permissions.xml" "$out/$name/permissions.p7s"
  cp "$ca/permissions_ca.pem" "$out/$name/permissions_ca.pem"
  cp "$ca/governance.p7s" "$out/$name/governance.p7s"
  if [ "$name" = foreign ]; then
    cp "$ca/foreign_ca.pem" "$out/$name/identity_ca.pem"
  else
    cp "$ca/identity_ca.pem" "$out/$name/identity_ca.pem"
  fi
  case $name in
    foreign | expired | revoked) ;;
    *) cp "$ca/identity_crl.pem" "$out/$name/identity_crl.pem" ;;
  esac
done
chmod 0644 "$out"/*/*.pem "$out"/*/*.p7s
chmod 0600 "$out"/*/key.pem
rm -f "$ca/openssl.err"
echo "$stamp" >"$out/.complete"
echo "make-security-demo: identities ${identities[*]} in $out"
