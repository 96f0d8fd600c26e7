name: demo
dds:
  domain_id: 0
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
topics:
  - name: /camera/cloud
    type: PointCloud
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 2}
  - name: /vacgrasp/objects
    type: ObjectEstimate
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
  - name: /vacgrasp/grasps
    type: GraspCommand
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
  - name: /gripper/status
    type: VacuumStatus
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
components:
  - id: camera
    plugin: file_sensor
    params:
      path: ../data/demo/frame_*.png
      intrinsics_file: ../data/demo/intrinsics.yaml
      rate_hz: 1
      loop: true
    outputs: {cloud: /camera/cloud}
  - id: perception
    plugin: perception
    params:
      object_estimator:
        cell_file: ../cells/default.yaml
        materials_file: ../materials.yaml
    inputs: {cloud: /camera/cloud}
    outputs: {objects: /vacgrasp/objects}
  - id: grasp_solver
    plugin: grasp_solver_lp
    params:
      gripper_file: ../grippers/paper_two_cup.yaml
      pick_order: highest_first
    inputs: {objects: /vacgrasp/objects}
    outputs: {grasps: /vacgrasp/grasps}
  - id: gripper
    plugin: vacuum_gripper_sim
    params:
      publish: on_change
      rate_hz: 50
      evacuation_time_constant_s: 0.05
      release_time_constant_s: 0.03
      hold_time_s: 0.1
    inputs: {grasps: /vacgrasp/grasps}
    outputs: {status: /gripper/status}
  - id: console
    plugin: console_printer
    params: {format: summary}
    inputs: {in: [/vacgrasp/objects, /vacgrasp/grasps, /gripper/status]}
