# expect: dds.initial_peers[0]: expected an IPv4 address, got 'not.an.ip'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [not.an.ip]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
