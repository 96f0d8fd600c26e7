# expect: no_such_cell.yaml
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: perception, plugin: perception, params: {object_estimator: {cell_file: no_such_cell.yaml}}, inputs: {cloud: /cloud}, outputs: {objects: /objects}}
