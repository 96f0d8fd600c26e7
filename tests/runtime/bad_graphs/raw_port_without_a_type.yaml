# expect: is untyped and nothing gives topic '/nobody_types_this'
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: rec, plugin: recorder, params: {output: /tmp/vacgrasp_bad_graph_x.mcap}, inputs: {topics: [/nobody_types_this]}}
