# expect-key: lagrange.structures[0].fixed_faces.bottom
# expect: unknown key
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials:
    - {name: glass, E: 78.5e9, nu: 0.3, rho: 1800}
  structures:
    - {name: wall, material: glass, min: [0, 0, 0], max: [0.02, 0.1, 0.6], fixed_faces: {bottom: true}}
