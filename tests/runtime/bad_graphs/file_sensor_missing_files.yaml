# expect: no_such_folder
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: cam, plugin: file_sensor, params: {path: no_such_folder/*.pcd}, outputs: {cloud: /cloud}}
