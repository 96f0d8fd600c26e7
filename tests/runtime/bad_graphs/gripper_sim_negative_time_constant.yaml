# expect: evacuation_time_constant_s: expected > 0
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
topics:
  - {name: /grasps, type: GraspCommand}
components:
  - {id: gripper, plugin: vacuum_gripper_sim, params: {evacuation_time_constant_s: -0.1}, inputs: {grasps: /grasps}, outputs: {status: /status}}
