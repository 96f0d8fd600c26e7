# expect: reliability
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
topics:
  - {name: /a, type: PointCloud, qos: {reliability: sometimes}}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
