# A small table with the floor visible beyond it (0.75 m below the table top):
# seen this flat, the floor can hold more points than the table, so the
# perception's plane choice must still pick the table. World: Z up, table top z = 0.
name: floor_beyond_table
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.05, 0.0], distance_m: 0.9, elevation_deg: 38, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [0.7, 0.5], thickness_m: 0.03, floor: true, height_m: 0.75}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
  beech: {density_kg_m3: 690}
objects:
  - name: board_box
    type: box
    size_m: [0.25, 0.18, 0.10]
    pose: {x_m: -0.08, y_m: 0.02, yaw_deg: 30}
    material: cardboard
  - name: rolling_pin
    type: lying_cylinder
    diameter_m: 0.05
    length_m: 0.40
    pose: {x_m: 0.08, y_m: -0.14, yaw_deg: 0}
    material: beech
