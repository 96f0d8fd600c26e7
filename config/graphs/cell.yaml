# The closed-loop demo cell run by a PLC over Modbus TCP (docs/plc.md):
# the PLC raises TRIGGER -> plc_bridge_modbus publishes /cell/trigger ->
# cell_controller (mode vision) triggers the camera on /camera/trigger ->
# file_sensor sends one frame -> perception -> grasp solver -> the controller
# reports CELL_PLANNED -> the bridge presents the result block to the PLC.
# Vision mode: the PLC runs the robot (and the gripper through its own I/O), so
# the job ends at PLANNED; the controller never commands the gripper here
# (docs/plc.md says why). The bridge listens on 127.0.0.1:1502; move it with
# `vacgrasp run config/graphs/cell.yaml --set plc.port=N` (and plc.address=0.0.0.0
# to reach it from the cell network).
name: cell
dds:
  domain_id: 0
  # The demo stays on this machine; drop these two lines to publish to the cell network.
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
topics:
  - name: /cell/trigger
    type: CellTrigger
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
  - name: /cell/status
    type: CellStatus
    # One sample per transition: a reader must see every one (deep history);
    # a late joiner gets the current state.
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 20}
  - name: /camera/trigger
    type: CellTrigger
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
  - name: /camera/cloud
    type: PointCloud
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 2}
  - name: /vacgrasp/objects
    type: ObjectEstimate
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
  - name: /vacgrasp/grasps
    type: GraspCommand
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
  - name: /gripper/command
    type: GripperCommand
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
  - name: /gripper/status
    type: VacuumStatus
    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}
components:
  - id: camera
    plugin: file_sensor
    params:
      path: ../data/demo/frame_*.png
      intrinsics_file: ../data/demo/intrinsics.yaml
      loop: true
    inputs: {trigger: /camera/trigger}     # one frame per job, taken after the trigger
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
  - id: controller
    plugin: cell_controller
    # the loop through the gripper (or PLC, HMI) and back is the cycle itself
    allow_cycle: true
    params:
      mode: vision
      gripper_file: ../grippers/paper_two_cup.yaml
    inputs:
      trigger: /cell/trigger
      cloud: /camera/cloud
      objects: /vacgrasp/objects
      grasps: /vacgrasp/grasps
      gripper_status: /gripper/status
    outputs:
      status: /cell/status
      gripper_command: /gripper/command
      camera_trigger: /camera/trigger
  # The gripper's state for the PLC's registers 110-114: the simulator picks
  # each plan's rank-0 grasp; a real cell drops it once its gripper publishes
  # /gripper/status.
  - id: gripper
    plugin: vacuum_gripper_sim
    params:
      publish: on_change
      rate_hz: 50
      hold_time_s: 0.1
    inputs: {grasps: /vacgrasp/grasps}
    outputs: {status: /gripper/status}
  - id: plc
    plugin: plc_bridge_modbus
    params:
      address: 127.0.0.1
      port: 1502
      word_order: big
      result_queue_depth: 8
      job_timeout_s: 3
      plc_heartbeat_timeout_s: 0
      gripper_file: ../grippers/paper_two_cup.yaml
    inputs:
      status: /cell/status
      grasps: /vacgrasp/grasps
      objects: /vacgrasp/objects
      gripper: /gripper/status
    outputs: {trigger: /cell/trigger}
