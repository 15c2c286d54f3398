# Issue #6 item 6: one 5 m rock cube sliding down a 45° chute into a 10 m deep still pool, raising
# an impulse wave (DESIGN.md §2.4). The chute's slope runs into the pool: the terrain is the
# water's static solid (cut cells), the cube couples to the water by penalty (docs/coupling.md)
# and to the terrain by contact (docs/contact.md). The depth gauges give the wave's height and
# its arrival along the pool; the far end is x = 60 m.
# STATUS: runs; energy not yet right, see README.md in this folder.
case:
  name: block_into_water
  description: "5 m cube down a 45 degree chute into a 10 m deep pool (issue 6)"
time:
  end_time: 10.0
output:
  history_interval: 0.02
  field_interval: 0.25
euler:
  origin: [-16, -5, 0]
  cells: [76, 10, 25]
  h: 1.0
  samples: 4
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: below, level: 10.0}
  gauges:
    - {name: near, x: 5.5, y: 0.5}
    - {name: mid, x: 30.5, y: 0.5}
    - {name: far, x: 58.5, y: 0.5}
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}
  source_rock:
    # 20 m up the slope (centre 2.5 m off it), rotated 45° about y to lie on it; m = 2.
    - {name: cube, material: rock, size: [5, 5, 5], center: [-12.37, 0, 15.91], rotation: [0, 45, 0], k: 0, m: 2}
terrain:
  - {type: chute, angle_deg: 45, slope_length: 30, runout_length: 80, width_slope: 10, width_runout_end: 10,
     origin: [0, 0, 0]}
contact: {friction_block_terrain: 0.2}
