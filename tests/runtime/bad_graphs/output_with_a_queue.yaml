# expect: unknown field 'queue'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, outputs: {out: {topic: /a, queue: {depth: 1}}}}
