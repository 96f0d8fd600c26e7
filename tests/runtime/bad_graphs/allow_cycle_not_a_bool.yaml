# expect: allow_cycle: expected true or false
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, outputs: {out: /a}, allow_cycle: sometimes}
