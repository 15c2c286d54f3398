# expect-key: contact.restitution_block_terrain
# expect-line: 9
# expect: must be > 0 and <= 1 (got 1.5)
case: {name: bad}
time: {end_time: 1}
lagrange:
  materials: [{name: rock, E: 1.0e10, nu: 0.25, rho: 2500}]
  source_rock: [{material: rock, size: [1, 1, 1], center: [0, 0, 1]}]
contact: {restitution_block_terrain: 1.5}
