object:
  mass_kg: 0.544
  com_scs_m: [0.0, 0.0, -0.025]
  surface_polygon_m:
    [[-0.20, -0.012], [0.20, -0.012], [0.20, 0.012], [-0.20, 0.012]]
gripper:
  cup_radius_m: 0.008
  cup_distance_m: 0.0392
  friction: 0.5
  min_contact_force_n: 0.0
  contact_model: ring
  vacuum_levels:
    - {name: I,   pressure_bar: 0.6, force_n: 4.0}
    - {name: II,  pressure_bar: 0.8, force_n: 8.0}
    - {name: III, pressure_bar: 1.4, force_n: 11.0}
safety_factor: 1.0
load_cases:
  - {tilt_x_deg: 0}
  - {tilt_x_deg: 30, accel_scs_mps2: [0, 0, 2.0]}
pose: {x_m: 0.04, y_m: 0.0, yaw_deg: 90}
