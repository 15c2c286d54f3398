# The study's source rock with its structural planes (DESIGN.md §2.3, docs/cohesive.md): a 25 m
# cube cut by k = 4 planes per axis into 125 blocks of 5 m, joined by cohesive damage interfaces
# (tn0 = ts0 = 0.8 MPa, delta_d = 1e-6 m, K = E / 2.5 m: the defaults), on a 45° plane (contact,
# mu = 0.2), 1 s. Gravity is ramped over 0.5 s (the equilibrium stage) before the release.
# Measured (riverblock run, this case; 2375 steps, 3.6 s wall): no plane damages (the free cube's
# planes carry compression and little shear: it slides as one body; with gravity at once instead,
# v_bar = 5.548 m/s at 1 s against g (sin 45° - 0.2 cos 45°) t = 5.549 m/s, also no damage);
# ledger error 8.9e-6.
case:
  name: cohesive_source_k4
  description: "25 m source cube, k = 4 (125 bonded 5 m blocks), on a 45 degree plane, 1 s"
time:
  end_time: 1.0
output:
  history_interval: 0.05
  field_interval: 0.5
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}   # nu = 0.25 is an assumption (DESIGN.md §2.2)
  equilibrium: {gravity_ramp: 0.5}
  source_rock:
    # The cube's base on the plane through the origin: centre 12.5 m along the normal (sin 45°, 0, cos 45°).
    - {name: source, material: rock, size: [25, 25, 25], center: [8.8388, 0, 8.8388], rotation: [0, 45, 0], k: 4, m: 1}
terrain:
  - {type: plane, point: [0, 0, 0], normal: [0.70710678, 0, 0.70710678], half_length_u: 200, half_length_v: 60}
contact:
  penalty_factor: 0.1
  restitution_block_block: 0.5
  restitution_block_terrain: 0.5
