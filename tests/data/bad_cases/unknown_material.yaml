# expect-key: lagrange.source_rock[0].material
# expect-line: 10
# expect: unknown material 'granit'
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials:
    - {name: granite, E: 5.0e10, nu: 0.25, rho: 2540}
  source_rock:
    - {material: granit, size: [1, 1, 1], center: [0, 0, 0]}
