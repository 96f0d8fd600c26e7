# Densities for the mass estimate (MODEL.md 2.5). kg/m^3; a hollow material's
# mass is density * shell volume, the shell wall_thickness_m thick.
# Values are handbook figures for the paper's objects' materials.
materials:
  default:        {density_kg_m3: 700.0}                                  # generic solid (wood-like)
  wood:           {density_kg_m3: 650.0}                                  # pine / beech rolling pin, wood stick
  plastic_solid:  {density_kg_m3: 950.0}                                  # HDPE
  board:          {density_kg_m3: 700.0, hollow: true, wall_thickness_m: 0.003}    # cardboard box, 3 mm wall
  pvc_pipe:       {density_kg_m3: 1400.0, hollow: true, wall_thickness_m: 0.0025}  # PVC pipe, 2.5 mm wall
  plastic_bottle: {density_kg_m3: 950.0, hollow: true, wall_thickness_m: 0.0005}   # PET/HDPE bottle, empty
