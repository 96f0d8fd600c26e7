# expect: dds.security.permissions: missing
dds:
  domain_id: 76
  security: {identity_ca: plugins/vacgrasp_plugin_text.so, identity_certificate: plugins/vacgrasp_plugin_text.so, private_key: plugins/vacgrasp_plugin_text.so, permissions_ca: plugins/vacgrasp_plugin_text.so, governance: plugins/vacgrasp_plugin_text.so}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
