# expect: input port 'grasps' carries vg::GraspCommand but topic '/a' is vg::PointCloud
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
  - {id: gripper, plugin: vacuum_gripper_sim, inputs: {grasps: /a}, outputs: {status: /status}}
