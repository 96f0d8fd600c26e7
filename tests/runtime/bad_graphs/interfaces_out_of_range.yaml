# expect: dds.interfaces[0]: expected an IPv4 address (four numbers 0..255), got '300.1.2.3'
dds: {domain_id: 76, interfaces: [300.1.2.3], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
