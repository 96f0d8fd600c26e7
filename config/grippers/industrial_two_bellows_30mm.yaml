# A realistic industrial two-cup end effector: two 1.5-fold bellows cups,
# 30 mm diameter (NBR, e.g. the common "SPB1 30" / "FSGA 30" class), 80 mm
# apart on a bar, one vacuum line from a compressed-air ejector with three
# set points.
#
# Holding force per cup (theoretical, normal to the surface):
#   force_n = pressure_pa * effective_area_m2 * efficiency
#   effective_area = pi * (d_eff / 2)^2 with d_eff = 26 mm (the lip's inner
#   sealing diameter of a 30 mm bellows cup), area = 5.31e-4 m^2
#   efficiency = 0.5: the bellows' own spring-back, lip deformation and
#   leakage on real surfaces (manufacturers' catalogues quote 40-60 % of
#   p * A for bellows cups)
#   0.3 bar = 30 kPa  -> 30e3 * 5.31e-4 * 0.5 =  7.96 N
#   0.5 bar = 50 kPa  -> 50e3 * 5.31e-4 * 0.5 = 13.27 N
#   0.7 bar = 70 kPa  -> 70e3 * 5.31e-4 * 0.5 = 18.58 N
# (0.7 bar below ambient is about the practical limit of a single-stage ejector.)
# No safety factor here: the problem's safety_factor (typically 1.5-2 for
# horizontal surfaces, Schmalz/VDI) multiplies the loads instead.
description: "Two 30 mm bellows cups, 80 mm apart, ejector at 0.3 / 0.5 / 0.7 bar"
cup_radius_m: 0.015           # outer lip radius: the disk that must lie on the surface
cup_distance_m: 0.080
friction: 0.5                 # NBR on dry cardboard/sheet metal (Schmalz uses 0.5; 0.1-0.2 when oily)
min_contact_force_n: 0.5      # keeps the lip pressed so the seal does not peel off
contact_model: ring           # a bellows lip carries some tilting moment
vacuum_levels:
  - {name: low,  pressure_bar: 0.3, force_n: 7.96}
  - {name: mid,  pressure_bar: 0.5, force_n: 13.27}
  - {name: high, pressure_bar: 0.7, force_n: 18.58}
stand_off_m: 0.08             # approach 8 cm above the surface (bellows stroke + clearance)
