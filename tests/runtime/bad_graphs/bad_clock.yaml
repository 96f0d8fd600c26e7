# expect: clock: expected system or replay, got 'wallclock'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
clock: wallclock
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
