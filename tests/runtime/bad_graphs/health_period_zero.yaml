# expect: period_s
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
health: {period_s: 0}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
