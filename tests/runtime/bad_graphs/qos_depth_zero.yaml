# expect: depth: expected >= 1
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
topics:
  - {name: /a, type: PointCloud, qos: {depth: 0}}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
