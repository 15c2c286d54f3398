# Numerical-fault test (docs/robustness.md, "Numerical faults"; tests/app/fault_cli.sh): a soft
# 0.2 m block dropped 3 m onto a stiff 2 m block resting on a plane, with a penalty factor far
# too low for it. The pair's penalty stiffness is the soft block's, k_p = f_p K V_e^(1/3)
# = 0.005 x 6.7e6 Pa x 0.2 m = 6.7e3 N/m; the 590 J of the fall need about 0.2 m of its four
# corners' depth, about its side: the contact check (depth > half the side) stops the run.
case:
  name: fault_block_into_block
  description: "a soft block falls into a stiff one with a too-soft penalty: contact penetration fault"
time:
  end_time: 1.2
output:
  field_interval: 0.2
  history_interval: 0.01
  checkpoint_step_interval: 200
lagrange:
  materials:
    - {name: stiff, E: 1.0e10, nu: 0.25, rho: 2500}
    - {name: soft, E: 1.0e7, nu: 0.25, rho: 2500}
  source_rock:
    - {name: base, material: stiff, size: [2, 2, 2], center: [0, 0, 0.9999], k: 0, m: 1, cohesion: false}
    - {name: drop, material: soft, size: [0.2, 0.2, 0.2], center: [0.3, 0.2, 5.1], k: 0, m: 1, cohesion: false}
terrain:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], half_length_u: 5, half_length_v: 5}
contact:
  penalty_factor: 0.005
  restitution_block_block: 0.5
  restitution_block_terrain: 0.5
