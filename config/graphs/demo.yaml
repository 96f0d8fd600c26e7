# The demo graph: bundled depth frames of three objects on a table
# (config/data/demo, rendered from config/scenes/demo_three_objects.yaml)
# -> perception -> grasp solver -> console. `make demo` runs it.
name: demo
dds:
  domain_id: 0
  # The demo stays on this machine; drop these two lines to publish to the cell network.
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
topics:
  - name: /camera/cloud
    type: PointCloud
    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 2}
components:
  - id: camera
    plugin: file_sensor
    params:
      path: ../data/demo/frame_*.png
      intrinsics_file: ../data/demo/intrinsics.yaml
      rate_hz: 2
      loop: true
    outputs: {cloud: /camera/cloud}
  - id: console
    plugin: console_printer
    params: {format: summary}
    inputs: {in: [/camera/cloud]}
