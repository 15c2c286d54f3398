# Dam break (Koshizuka & Oka 1996) as cases/dam_break_wc.yaml (c0 = 30 m/s, Mach <= 0.08) on a grid twice as
# coarse, h = 0.584/58 m = 10.07 mm: the coarsest run of the convergence study (docs/validation.md).
case:
  name: dam_break_wc_h10mm
  description: "Koshizuka & Oka (1996) water column collapse, rigid tank, h = 10 mm, c0 = 30 m/s"
time:
  end_time: 0.5
output:
  history_interval: 0.0025
  field_interval: 0.025
euler:
  origin: [0, 0, 0]
  cells: [58, 4, 58]
  h: 0.01006896551724138
  material: {rho0: 1000, c0: 30, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.04027586206896552, 0.292]}
