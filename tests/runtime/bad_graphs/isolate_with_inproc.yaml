# expect: isolate: an isolated component runs in a child process, which middleware inproc (one process, no network) cannot reach
dds: {middleware: inproc}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}, isolate: true}
