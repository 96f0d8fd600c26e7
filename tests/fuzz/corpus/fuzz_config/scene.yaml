# Demo scene: three of the paper's objects on one table (used by the demo graph
# and the perception speed benchmark). World frame: Z up, table top z = 0.
# Kinect-class camera 1.0 m from the table centre, 55 deg above it.
name: demo_three_objects
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.05, 0.0], distance_m: 1.0, elevation_deg: 55, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
  beech: {density_kg_m3: 690}
  water_filled: {density_kg_m3: 1000}
objects:
  - name: board_box
    type: box
    size_m: [0.25, 0.18, 0.10]
    pose: {x_m: -0.17, y_m: 0.10, yaw_deg: 20}
    material: cardboard
  - name: rolling_pin
    type: lying_cylinder
    diameter_m: 0.05
    length_m: 0.40
    pose: {x_m: 0.05, y_m: -0.10, yaw_deg: -15}
    material: beech
  - name: plastic_bottle
    type: standing_cylinder
    diameter_m: 0.08
    height_m: 0.25
    pose: {x_m: 0.18, y_m: 0.16, yaw_deg: 0}
    material: water_filled
