# expect: component 'r' (plugin test_relay) failed to construct: asked to fail in the constructor
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
  - {id: r, plugin: test_relay, params: {fail_in_constructor: true}, inputs: {in: /a}, outputs: {out: /b}}
