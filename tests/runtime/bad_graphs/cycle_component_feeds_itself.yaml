# expect: the graph has a cycle 'echo' -> /x -> 'echo'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: echo, plugin: test_relay, inputs: {in: /x}, outputs: {out: /x}}
