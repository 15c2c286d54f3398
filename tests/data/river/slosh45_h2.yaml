# Water released at the top of a 45° bed through the cell diagonals (the river case's source
# slope) runs down, sloshes and leaves films on the bed: the test of validation/river_blocking/face_energy.py
# (and the case behind TerrainCells.WaterSloshingOnASlopeLeavesFilmsThatGainNoEnergy).
case:
  name: slosh45_h2
  description: "wedge of water sloshing on a 45 deg cut-cell bed (film energy check)"
time:
  end_time: 1.0
output:
  history_interval: 0.01
  field_interval: 0.5
euler:
  origin: [0, 0, 0]
  cells: [40, 3, 18]
  h: 0.02
  samples: 4
  material: {rho0: 1000, c0: 40, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: wall}
  water:
    - {type: box, min: [0.0, 0, 0.2], max: [0.12, 0.06, 0.36]}
terrain:
  - {type: plane, point: [0.0, 0.03, 0.3], normal: [1, 0, 1], half_length_u: 2, half_length_v: 1}
