# expect: must be of type Clock
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
clock: replay
topics:
  - {name: /clock, type: PointCloud}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
