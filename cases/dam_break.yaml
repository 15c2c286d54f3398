# Dam break (water column collapse), Koshizuka & Oka (1996) — DESIGN.md §3.1.
# Water column 0.146 m wide, 0.292 m high at the left end of a tank 0.584 m wide and high;
# a thin 3-D slab 4 cells thick with free-slip walls front and back and a free-slip floor.
# Euler cell 0.005 m as in the study: 0.584 m is 116.8 cells, so the grid is 117 cells wide
# (0.585 m) and the right wall stands 1 mm further out than in the experiment; the surge front
# is compared before it reaches that wall.
# Measured surge front: ../shared/data/koshizuka_oka_1996_front_pysph.csv (validation/dam_break/).
case:
  name: dam_break
  description: "Koshizuka & Oka (1996) water column collapse, rigid tank, h = 5 mm"
time:
  end_time: 1.0            # s; the front reaches the far wall at t ≈ 0.26 s
output:
  history_interval: 0.005  # s
  field_interval: 0.02     # s
euler:
  origin: [0, 0, 0]
  cells: [117, 4, 117]
  h: 0.005
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.02, 0.292]}
