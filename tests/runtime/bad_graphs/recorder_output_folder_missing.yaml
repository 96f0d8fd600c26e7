# expect: does not exist
dds: {domain_id: 76, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
  - {id: rec, plugin: recorder, params: {output: /nonexistent_vacgrasp_folder/x.mcap}, inputs: {topics: [/a]}}
