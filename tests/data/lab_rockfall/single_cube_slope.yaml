# One granite cube of the laboratory rockfall (0.1 m, rho = 2540 kg/m^3, mu = 0.63, e = 0.40 on the
# slabs) released at rest on the 35° slope of the chute, 1 s: the test
# tests/app/lab_rockfall_single_cube.py checks its acceleration against the rigid-block truth
# a = g (sin 35° - mu cos 35°) = 0.56418 m/s^2 (tan 35° = 0.700 > mu: it slides) and the lab-rockfall
# metrics of its final state against the travel 1/2 a t^2 along the slope. E = 5 GPa as in the
# cases (the truth does not depend on E). The cube's base centre is 2 m up the slope from the break:
# centre = (-2 cos 35° + 0.05 sin 35°, 0, 2 sin 35° + 0.05 cos 35°) m, rotated 35° about y.
case:
  name: single_cube_slope
  description: "one 0.1 m granite cube sliding on the 35 degree chute slope, mu = 0.63 (test)"
time:
  end_time: 1.0
output:
  history_interval: 0.01
  field_interval: 0
  checkpoint_at_end: false
lagrange:
  materials:
    - {name: granite, E: 5.0e9, nu: 0.25, rho: 2540}
  source_rock:
    - {name: cube, material: granite, size: [0.1, 0.1, 0.1], center: [-1.609625267, 0, 1.188110475], rotation: [0, 35, 0],
       k: 0, m: 1, cohesion: false}
terrain:
  - {type: chute, angle_deg: 35, slope_length: 4, runout_length: 10, width_slope: 2, width_runout_end: 6,
     origin: [0, 0, 0]}
contact:
  penalty_factor: 0.05
  friction_block_block: 0.63
  friction_block_terrain: 0.63
  restitution_block_block: 0.37
  restitution_block_terrain: 0.40
