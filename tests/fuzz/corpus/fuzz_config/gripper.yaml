# The two-cup vacuum gripper of the paper (seed 000, section IV, Tables II and III).
# Cup lip radius and spacing: the paper states neither; r = 8 mm is a common
# 16 mm cup and d = 39.2 mm is the spacing that makes Table III's 2.67 N and
# 8.13 N consistent for a 0.544 kg rolling pin (MODEL.md section 4, docs/model.md).
# Levels: the three ranges of Table II; force_n is the top of each range, per cup.
description: "Paper two-cup gripper (Table II levels I-III)"
cup_radius_m: 0.008
cup_distance_m: 0.0392
friction: 0.5                 # rubber on wood/cardboard/plastic, dry: 0.5 is the usual design value
min_contact_force_n: 0.0      # the paper: N > 0 only
contact_model: point          # the paper's model; ring for tilted handling (docs/model.md)
vacuum_levels:                # force per cup
  - {name: I,   pressure_bar: 0.6, force_n: 4.0}
  - {name: II,  pressure_bar: 0.8, force_n: 8.0}
  - {name: III, pressure_bar: 1.4, force_n: 11.0}
stand_off_m: 0.05             # pre-grasp pose 5 cm above the surface along its normal
