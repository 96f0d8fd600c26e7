# Plastic bottle, full of water (standing), yaw 0 deg
# Paper (section IV, Table I) object, synthetic stand-in. Dimensions: diameter 0.08 m, height 0.25 m, water-filled 1000 kg/m^3 -> 1.257 kg
# (the paper states none; these are realistic values, see docs/synthetic.md).
# World frame: Z up, table top z = 0. Camera: Kinect-class 640x480, fx = fy = 525,
# looking down at the object from 0.8 m at 50 deg elevation (the bench
# overrides the distance and the noise seed).
name: plastic_bottle_0deg
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.25], distance_m: 0.8, elevation_deg: 50, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  water_filled: {density_kg_m3: 1000}
objects:
  - name: plastic_bottle
    type: standing_cylinder
    diameter_m: 0.08
    height_m: 0.25
    pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 0}
    material: water_filled
