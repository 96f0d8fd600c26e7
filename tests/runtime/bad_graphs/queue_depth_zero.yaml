# expect: depth: expected >= 1 and <= 100000, got 0
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
  - {id: sink, plugin: test_sink, params: {output_file: /tmp/vacgrasp_bad_graph_never_written}, inputs: {in: {topic: /a, queue: {depth: 0}}}}
