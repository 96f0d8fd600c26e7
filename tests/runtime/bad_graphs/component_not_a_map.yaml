# expect: components[0]: expected a map {id, plugin, params, inputs, outputs}
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - just a string
