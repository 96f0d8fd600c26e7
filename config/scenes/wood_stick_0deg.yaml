# Wood stick (solid oak dowel), yaw 0 deg
# Paper (section IV, Table I) object, synthetic stand-in. Dimensions: diameter 0.04 m, length 0.45 m, oak 750 kg/m^3 -> 0.424 kg
# (the paper states none; these are realistic values, see docs/synthetic.md).
# World frame: Z up, table top z = 0. Camera: Kinect-class 640x480, fx = fy = 525,
# looking down at the object from 0.8 m at 50 deg elevation (the bench
# overrides the distance and the noise seed).
name: wood_stick_0deg
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.04], distance_m: 0.8, elevation_deg: 50, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  oak: {density_kg_m3: 750}
objects:
  - name: wood_stick
    type: lying_cylinder
    diameter_m: 0.04
    length_m: 0.45
    pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 0}
    material: oak
