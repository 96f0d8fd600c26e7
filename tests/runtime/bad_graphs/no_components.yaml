# expect: components: expected a non-empty list of components
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components: []
