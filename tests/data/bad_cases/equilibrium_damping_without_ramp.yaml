# expect-key: lagrange.equilibrium.damping
# expect-line: 9
# expect: kinetic damping acts during the equilibrium stage only: set lagrange.equilibrium.gravity_ramp > 0
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}
  equilibrium: {damping: 100}
  source_rock:
    - {material: rock, size: [1, 1, 1], center: [0, 0, 0], k: 1}
