# The study's source rock (DESIGN.md §2.3): a 25 m cube cut by k = 4 planes per axis into
# 125 blocks of 5 m, resting on a 45° slope (rotated 45° about y), one hexahedron per block.
# No terrain here: the 125 blocks, bonded by the cohesive interfaces of their planes (on by default,
# docs/cohesive.md), fall freely under gravity as one body (a free fall loads no plane).
case:
  name: source_rock_k4
  description: "25 m source cube, k = 4 (125 blocks), on a 45 degree slope"
time:
  end_time: 2.0
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}   # nu = 0.25 is an assumption (DESIGN.md §2.2)
  source_rock:
    - {name: source, material: rock, size: [25, 25, 25], center: [0, 0, 120], rotation: [0, 45, 0], k: 4, m: 1}
