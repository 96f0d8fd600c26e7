# expect: unknown plugin 'no_such_plugin'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: a, plugin: no_such_plugin}
