# expect: missing required parameter 'output_file'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
  - {id: sink, plugin: test_sink, inputs: {in: /a}}
