# Two boxes of the same height touching flush in an L: one flat top, no seam a
# depth camera can see. Perception keeps them as one cluster and must flag it
# QUALITY_MERGED_SUSPECTED (the footprint is an L). World: Z up, table top z = 0.
name: touching_flush_l
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.05, 0.0], distance_m: 0.9, elevation_deg: 55, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
objects:
  - name: long_box
    type: box
    size_m: [0.24, 0.08, 0.08]
    pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 0}
    material: cardboard
  - name: leg_box
    type: box
    size_m: [0.08, 0.16, 0.08]
    pose: {x_m: 0.08, y_m: 0.12, yaw_deg: 0}   # its front face touches long_box's back face (y = 0.04)
    material: cardboard
