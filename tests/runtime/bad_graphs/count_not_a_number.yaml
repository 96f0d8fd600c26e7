# expect: count: expected an integer, got 'many'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: many}, outputs: {out: /a}}
