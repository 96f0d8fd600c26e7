# expect: middleware
dds: {domain_id: 76, middleware: zeromq}
components:
  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}
