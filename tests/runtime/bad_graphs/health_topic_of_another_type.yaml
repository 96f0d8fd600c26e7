# expect: is the health topic (health.topic) and carries vg::ProcessHealth, not vg::PointCloud
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
topics:
  - {name: /vacgrasp/health, type: PointCloud}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
