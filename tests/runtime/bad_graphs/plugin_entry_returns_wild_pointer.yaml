# expect: which is not readable memory
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: p, plugin: test_wild_info}
