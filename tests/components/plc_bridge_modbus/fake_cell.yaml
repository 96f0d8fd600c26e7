# The PLC bridge against a stand-in for the cell controller (test plugin
# fake_cell_controller), in one process (inproc). The tests move the port and
# the fake's behaviour with --set.
name: plc_fake_cell
dds: {middleware: inproc}
topics:
  - {name: /cell/trigger, type: CellTrigger, qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}}
  - {name: /cell/status, type: CellStatus, qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 10}}
  - {name: /vacgrasp/grasps, type: GraspCommand, qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}}
  - {name: /vacgrasp/objects, type: ObjectEstimate, qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}}
  - {name: /gripper/status, type: VacuumStatus, qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1}}
components:
  - id: plc
    plugin: plc_bridge_modbus
    params:
      port: 15020
      gripper_file: ../../../config/grippers/paper_two_cup.yaml
    inputs: {status: /cell/status, grasps: /vacgrasp/grasps, objects: /vacgrasp/objects, gripper: /gripper/status}
    outputs: {trigger: /cell/trigger}
  - id: controller
    plugin: fake_cell_controller
    # the loop through the gripper (or PLC, HMI) and back is the cycle itself
    allow_cycle: true
    params: {}
    inputs: {trigger: /cell/trigger}
    outputs: {status: /cell/status, grasps: /vacgrasp/grasps, objects: /vacgrasp/objects, gripper: /gripper/status}
