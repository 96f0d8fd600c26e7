# expect: stop_timeout_s: expected > 0 and <= 3600 (seconds), got '-2'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
stop_timeout_s: -2
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
