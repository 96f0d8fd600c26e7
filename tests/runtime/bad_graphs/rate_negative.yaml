# expect: rate_hz: expected > 0, got -1
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {rate_hz: -1}, outputs: {out: /a}}
