# expect-key: terrain[0].path
# expect-line: 9
# expect: no such file
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials: [{name: rock, E: 1.0e10, nu: 0.25, rho: 2500}]
terrain:
  - {type: file, path: no_such_terrain.stl}
