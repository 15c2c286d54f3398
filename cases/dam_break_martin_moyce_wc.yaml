# Martin & Moyce (1952), n^2 = 2: a water column a = 2.25 in = 0.05715 m wide and 2a high collapsing
# in a long tank (10a here, so the front never meets the far wall before T = t sqrt(2g/a) = 3.3, the
# last measured point); h = a/29 = 1.97 mm (issue #3). Weakly compressible: c0 = 30 m/s, Mach <=
# sqrt(2 g 2a)/c0 = 0.05 (DESIGN.md §2.1 allows it as a user's choice). A thin slab (4 cells) with
# free-slip walls. Gauge "back" measures the residual column height at the back wall.
case:
  name: dam_break_martin_moyce_wc
  description: "Martin & Moyce (1952) n^2 = 2 column collapse, a = 57.15 mm, h = a/29, c0 = 30 m/s"
time:
  end_time: 0.45
output:
  history_interval: 0.001
  field_interval: 0.05
euler:
  origin: [0, 0, 0]
  cells: [290, 4, 62]
  h: 0.00197069
  material: {rho0: 1000, c0: 30, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.05715, 0.00788276, 0.1143]}
  gauges:
    - {name: back, x: 0.0009853, y: 0.0039414}
