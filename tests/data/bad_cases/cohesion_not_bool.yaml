# expect-key: lagrange.source_rock[0].cohesion
# expect-line: 10
# expect: expected true or false (got 'sometimes')
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}
  source_rock:
    - {material: rock, size: [1, 1, 1], center: [0, 0, 0], k: 1, cohesion: sometimes}
