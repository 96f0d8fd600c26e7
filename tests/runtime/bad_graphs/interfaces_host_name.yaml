# expect: dds.interfaces[0]: expected an IPv4 address, got 'localhost' (host names are not resolved
dds: {domain_id: 76, interfaces: [localhost], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
