# expect: the graph has a cycle 'a' -> /y -> 'b' -> /x -> 'a'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: a, plugin: test_relay, inputs: {in: /x}, outputs: {out: /y}}
  - {id: b, plugin: test_relay, inputs: {in: /y}, outputs: {out: /x}}
