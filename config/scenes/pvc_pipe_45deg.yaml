# PVC pipe (hollow, open at both ends), yaw 45 deg
# Paper (section IV, Table I) object, synthetic stand-in. Dimensions: outer diameter 0.090 m, wall 4.3 mm (EN 1452 PN10), length 0.35 m, PVC 1400 kg/m^3 -> 0.567 kg
# (the paper states none; these are realistic values, see docs/synthetic.md).
# World frame: Z up, table top z = 0. Camera: Kinect-class 640x480, fx = fy = 525,
# looking down at the object from 0.8 m at 50 deg elevation (the bench
# overrides the distance and the noise seed).
name: pvc_pipe_45deg
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.09], distance_m: 0.8, elevation_deg: 50, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  pvc: {density_kg_m3: 1400}
objects:
  - name: pvc_pipe
    type: hollow_pipe
    diameter_m: 0.090
    wall_thickness_m: 0.0043
    length_m: 0.35
    pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 45}
    material: pvc
