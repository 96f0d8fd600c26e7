# expect: cannot load
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
plugin_path: [plugins]
components:
  - {id: t, plugin: text}
