#!/bin/sh
# Makes a throw-away DDS-Security PKI for tests and lab set-ups: an ECDSA P-256
# CA, one identity certificate per participant name, a governance file
# (everything encrypted, unauthenticated participants denied) and a permissions
# file (every subject may publish and subscribe to every topic; a NAME given as
# NAME:readonly, e.g. an HMI, may subscribe to every topic and publish none),
# both S/MIME signed by the CA. Production cells use the plant's PKI instead: its CA, its
# keys (never generated next to the graph), and permissions narrowed per node.
#
# Usage: make-test-certs.sh OUT_DIR NAME[:readonly] [NAME[:readonly]...]
#   writes OUT_DIR/ca.pem, ca.key, NAME.pem, NAME.key, governance.xml/.p7s,
#   permissions.xml/.p7s. Subjects are "CN=NAME".
set -eu
if [ $# -lt 2 ]; then
  echo "usage: $0 OUT_DIR NAME[:readonly] [NAME[:readonly]...]" >&2
  exit 2
fi
command -v openssl >/dev/null 2>&1 || { echo "$0: the openssl command is missing (apt-get install openssl)" >&2; exit 1; }
out=$1
shift
mkdir -p "$out"
cd "$out"

# The CA (self-signed, ECDSA P-256: the curve PKI-DH supports besides RSA-2048).
openssl ecparam -name prime256v1 -genkey -noout -out ca.key
openssl req -x509 -new -key ca.key -sha256 -days 3650 -subj "/CN=vacgrasp test CA" -out ca.pem \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature"

grants=""
for arg in "$@"; do
  name=${arg%:readonly}
  openssl ecparam -name prime256v1 -genkey -noout -out "$name.key"
  openssl req -new -key "$name.key" -sha256 -subj "/CN=$name" -out "$name.csr"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -sha256 -days 3650 -out "$name.pem"
  rm -f "$name.csr"
  domains="<domains><id_range><min>0</min><max>232</max></id_range></domains>"
  if [ "$arg" != "$name" ]; then
    # Read-only (an HMI, a dashboard): subscribe to everything, publish nothing.
    # The deny rule comes first: rules are checked in order, and DENY is also the default.
    rules="<deny_rule>
        $domains
        <publish><topics><topic>*</topic></topics></publish>
      </deny_rule>
      <allow_rule>
        $domains
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>"
  else
    rules="<allow_rule>
        $domains
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>"
  fi
  grants="$grants
    <grant name=\"$name\">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after></validity>
      $rules
      <default>DENY</default>
    </grant>"
done

cat > governance.xml <<'GOV'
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
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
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
GOV

cat > permissions.xml <<PERM
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>$grants
  </permissions>
</dds>
PERM

# S/MIME signatures (clear-signed multipart S/MIME, as Fast DDS reads them), verified by Access-Permissions with permissions_ca.
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.pem -inkey ca.key
openssl smime -sign -in permissions.xml -text -out permissions.p7s -signer ca.pem -inkey ca.key
rm -f ca.srl
