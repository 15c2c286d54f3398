# Dam break (Koshizuka & Oka 1996) as cases/dam_break_wc.yaml (c0 = 30 m/s, Mach <= 0.08) on a grid twice as
# fine, h = 2.5 mm (234 cells = 0.585 m): the finest run of the convergence study (docs/validation.md).
case:
  name: dam_break_wc_h2p5mm
  description: "Koshizuka & Oka (1996) water column collapse, rigid tank, h = 2.5 mm, c0 = 30 m/s"
time:
  end_time: 0.5
output:
  history_interval: 0.0025
  field_interval: 0.025
euler:
  origin: [0, 0, 0]
  cells: [234, 4, 234]
  h: 0.0025
  material: {rho0: 1000, c0: 30, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.01, 0.292]}
