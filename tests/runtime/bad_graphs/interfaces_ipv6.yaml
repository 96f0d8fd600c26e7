# expect: dds.interfaces[0]: '::1' is an IPv6 address
dds: {domain_id: 76, interfaces: ["::1"], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
