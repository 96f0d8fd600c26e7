# expect: no_such_gripper.yaml
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: solver, plugin: grasp_solver_lp, params: {gripper_file: no_such_gripper.yaml}, inputs: {objects: /objects}, outputs: {grasps: /grasps}}
