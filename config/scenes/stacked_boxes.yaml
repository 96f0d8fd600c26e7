# Stacked objects: a small box resting on a larger one (pose.z_m = the big box's
# height) and a rolling pin beside them. World: Z up, table top z = 0.
name: stacked_boxes
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.05], distance_m: 0.9, elevation_deg: 55, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
  beech: {density_kg_m3: 690}
objects:
  - name: big_box
    type: box
    size_m: [0.30, 0.20, 0.10]
    pose: {x_m: -0.05, y_m: 0.02, yaw_deg: 10}
    material: cardboard
  - name: small_box
    type: box
    size_m: [0.12, 0.10, 0.06]
    pose: {x_m: -0.06, y_m: 0.02, z_m: 0.10, yaw_deg: 35}
    material: cardboard
  - name: rolling_pin
    type: lying_cylinder
    diameter_m: 0.05
    length_m: 0.40
    pose: {x_m: 0.05, y_m: -0.18, yaw_deg: 0}
    material: beech
