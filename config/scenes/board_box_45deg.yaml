# Board box (cardboard, closed, hollow: 4 mm wall), yaw 45 deg
# Paper (section IV, Table I) object, synthetic stand-in. Dimensions: 0.25 x 0.18 x 0.10 m, corrugated board 4 mm, 150 kg/m^3 -> 0.10 kg
# (the paper states none; these are realistic values, see docs/synthetic.md).
# World frame: Z up, table top z = 0. Camera: Kinect-class 640x480, fx = fy = 525,
# looking down at the object from 0.8 m at 50 deg elevation (the bench
# overrides the distance and the noise seed).
name: board_box_45deg
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.1], distance_m: 0.8, elevation_deg: 50, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
objects:
  - name: board_box
    type: box
    size_m: [0.25, 0.18, 0.10]
    pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 45}
    material: cardboard
