# expect: component ABI version 42
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: old, plugin: test_bad_abi}
