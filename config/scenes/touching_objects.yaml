# Touching objects: two boxes side by side in contact and a bottle against the
# second box. Plain Euclidean clustering merges them; the perception must split
# them (issue 3). World: Z up, table top z = 0.
name: touching_objects
seed: 1
rate_hz: 5
camera:
  intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}
  orbit: {target_m: [0.0, 0.0, 0.0], distance_m: 0.9, elevation_deg: 55, azimuth_deg: 0}
noise: {model: kinect}
table: {size_m: [1.2, 0.8], thickness_m: 0.03}
materials:
  cardboard: {density_kg_m3: 150, wall_thickness_m: 0.004}
  water_filled: {density_kg_m3: 1000}
objects:
  - name: box_low
    type: box
    size_m: [0.20, 0.15, 0.08]
    pose: {x_m: -0.10, y_m: 0.0, yaw_deg: 0}
    material: cardboard
  - name: box_high
    type: box
    size_m: [0.16, 0.15, 0.14]
    pose: {x_m: 0.08, y_m: 0.0, yaw_deg: 0}      # its left face touches box_low's right face at x = 0
    material: cardboard
  - name: bottle
    type: standing_cylinder
    diameter_m: 0.08
    height_m: 0.25
    pose: {x_m: 0.08, y_m: -0.115, yaw_deg: 0}   # touches box_high's front face (y = -0.075)
    material: water_filled
