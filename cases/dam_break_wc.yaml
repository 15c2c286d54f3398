# Dam break (Koshizuka & Oka 1996, DESIGN.md §3.1) at the study's Euler cell h = 5 mm, weakly
# compressible: c0 = 30 m/s (Mach <= sqrt(2 g 0.292 m)/c0 = 0.08), a user's choice for speed that
# DESIGN.md §2.1 allows; cases/dam_break.yaml is the same run with the physical c0 = 1500 m/s.
# Grid 117 cells = 0.585 m (0.584 m / 5 mm = 116.8): the far wall stands 1 mm further out.
case:
  name: dam_break_wc
  description: "Koshizuka & Oka (1996) water column collapse, rigid tank, h = 5 mm, c0 = 30 m/s"
time:
  end_time: 0.5
output:
  history_interval: 0.0025
  field_interval: 0.025
euler:
  origin: [0, 0, 0]
  cells: [117, 4, 117]
  h: 0.005
  material: {rho0: 1000, c0: 30, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.02, 0.292]}
