# The demo graph: bundled depth frames of three objects on a table
# (config/data/demo, rendered from config/scenes/demo_three_objects.yaml)
# -> perception -> grasp solver -> simulated gripper -> console. `make demo` runs it.
# Swap the solver by changing one line: plugin: grasp_solver_ipopt.
name: demo
dds:
  domain_id: 0
  # The demo stays on this machine; drop these two lines to publish to the cell network.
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
    # Commands a late joiner (robot, PLC bridge) must not miss.
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
  - name: /gripper/status
    type: VacuumStatus
    # A PLC or HMI that joins late must see the gripper's current state.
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
    plugin: grasp_solver_ipopt
    params:
      gripper_file: ../grippers/paper_two_cup.yaml
      pick_order: highest_first
    inputs: {objects: /vacgrasp/objects}
    outputs: {grasps: /vacgrasp/grasps}
  # Picks each command's rank-0 grasp. A brisk gripper, publishing on state
  # changes only, so each frame prints a whole pick (EVACUATING, HOLDING,
  # RELEASED, IDLE) before the next frame and `make demo` stops after a fixed
  # count: 1 initial IDLE + 3 frames x (objects + grasps + 4 states) = 19 samples.
  # A real cell drops this component once its gripper publishes /gripper/status
  # (or keeps it, `publish: periodic`, the 20 Hz default, to rehearse its PLC).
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
