# Dam break (Koshizuka & Oka 1996, DESIGN.md §3.1) with the physical water c0 = 1500 m/s on a
# coarse 1 cm grid (58 cells across the 0.584 m tank), so that the physical-c0 run is affordable
# (≈ 1.6e5 steps for 0.5 s); cases/dam_break.yaml is the study's 5 mm grid.
case:
  name: dam_break_c1500_h10mm
  description: "Koshizuka & Oka (1996) water column collapse, rigid tank, h = 0.584/58 m, c0 = 1500 m/s"
time:
  end_time: 0.5
output:
  history_interval: 0.0025
  field_interval: 0.05
euler:
  origin: [0, 0, 0]
  cells: [58, 4, 58]
  h: 0.01006896551724138
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.04027586206896552, 0.292]}
