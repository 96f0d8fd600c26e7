dds: {domain: 72, middleware: fastdds, interfaces: [127.0.0.1]}
clock: system
topics:
  /cloud: {type: PointCloud, qos: {reliability: reliable, depth: 2}}
components:
  - id: cam
    plugin: file_sensor
    params: {path: a.pcd, rate_hz: 2}
    outputs: {cloud: /cloud}
  - id: seg
    plugin: perception
    inputs: {cloud: {topic: /cloud, queue: 2, policy: latest}}
