# expect: output port 'out' carries vg::PointCloud but topic '/grasps' is vg::GraspCommand
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
topics:
  - {name: /grasps, type: GraspCommand}
components:
  - {id: src, plugin: test_source, outputs: {out: /grasps}}
