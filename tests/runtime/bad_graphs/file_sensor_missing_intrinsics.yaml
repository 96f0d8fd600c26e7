# expect: no_such_intrinsics.yaml
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: cam, plugin: file_sensor, params: {path: ../../../config/data/demo/frame_*.png, intrinsics_file: no_such_intrinsics.yaml}, outputs: {cloud: /cloud}}
