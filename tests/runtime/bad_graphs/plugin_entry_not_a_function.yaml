# expect: vacgrasp_plugin_entry is not a function
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: p, plugin: test_bad_entry}
