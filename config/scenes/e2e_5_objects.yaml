# End-to-end benchmark scene (bench/e2e): 5 object(s) on the table, apart
# from each other (the benchmark measures speed, not the segmentation of
# touching objects). World: Z up, table top z = 0. Kinect-class camera 1.25 m
# from the table centre, 60 deg above it, so the whole table is in view.
name: e2e_5
seed: 1
rate_hz: 30
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.0], distance_m: 1.25, elevation_deg: 60, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
  beech: {density_kg_m3: 690}
  water_filled: {density_kg_m3: 1000}
objects:
  - name: object_1
    type: box
    size_m: [0.12, 0.09, 0.07]
    pose: {x_m: -0.300, y_m: -0.150, yaw_deg: -45}
    material: cardboard
  - name: object_2
    type: lying_cylinder
    diameter_m: 0.05
    length_m: 0.14
    pose: {x_m: 0.000, y_m: -0.150, yaw_deg: -8}
    material: beech
  - name: object_3
    type: box
    size_m: [0.10, 0.07, 0.05]
    pose: {x_m: 0.300, y_m: -0.150, yaw_deg: 29}
    material: beech
  - name: object_4
    type: standing_cylinder
    diameter_m: 0.07
    height_m: 0.10
    pose: {x_m: -0.150, y_m: 0.150, yaw_deg: 0}
    material: water_filled
  - name: object_5
    type: box
    size_m: [0.12, 0.09, 0.07]
    pose: {x_m: 0.150, y_m: 0.150, yaw_deg: 13}
    material: cardboard
