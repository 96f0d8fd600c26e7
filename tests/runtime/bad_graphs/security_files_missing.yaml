# expect: dds.security.identity_ca: file not found
dds:
  domain_id: 76
  security: {identity_ca: nope/ca.pem, identity_certificate: nope/a.pem, private_key: nope/a.key, permissions_ca: nope/ca.pem, governance: nope/g.p7s, permissions: nope/p.p7s}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
