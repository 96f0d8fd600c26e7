# expect: inputs: expected a map {port: topic}
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
  - {id: relay, plugin: test_relay, inputs: [/a], outputs: {out: /b}}
