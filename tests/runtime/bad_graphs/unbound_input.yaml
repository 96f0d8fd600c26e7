# expect: input port 'in' is not bound
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: sink, plugin: test_sink, params: {output_file: /tmp/vacgrasp_bad_graph_never_written}}
