# expect: no_such_recording.mcap
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: player, plugin: player, params: {file: no_such_recording.mcap}}
