# The study's source rock with its structural planes on the valley (DESIGN.md §2.3, §3.2), dry:
# the 25 m cube cut by k = 4 planes per axis into 125 blocks of 5 m joined by cohesive interfaces
# (defaults: tn0 = ts0 = 0.8 MPa, delta_d = 1e-6 m, K = E / 2.5 m), on the 45° source slope of the
# valley as in cases/dry_avalanche_k9.yaml, gravity ramped over 0.5 s, 12 s (issue #5 item 6, k = 4).
# Measured (session 3, riverblock run of this case, 24,350 steps, 33 min wall on the loaded 2-core
# machine, one rank): the cube slides intact (no damage) at v_bar = 40.8 m/s at 7.60 s (Coulomb:
# g (sin 45° - 0.2 cos 45°) (t - 0.25 s) = 40.8 m/s), meets the valley foot and breaks up at once:
# 45 of its 300 interfaces broken by 7.65 s, 276 by 7.70 s, all by 7.85 s; cohesive damage
# dissipation 0.618 MJ. Energy balance error 5e-10 of the largest ledger term before the impact,
# 0.11 at 12 s (the contact's, docs/contact.md).
case:
  name: source_rock_k4_valley
  description: "25 m source cube, k = 4 bonded (cohesive planes, defaults), on the valley slope, dry, 12 s"
time:
  end_time: 12.0
output:
  history_interval: 0.05
  field_interval: 0.5
lagrange:
  equilibrium: {gravity_ramp: 0.5}
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}   # nu = 0.25 is an assumption (DESIGN.md §2.2)
  source_rock:
    - {name: source, material: rock, size: [25, 25, 25], center: [-107.2317, 75, 124.9117], rotation: [0, 45, 0], k: 4, m: 1}
terrain:
  - {type: valley, source_angle_deg: 45, opposite_angle_deg: 30, bed_width: 2.68, river_length: 150,
     source_height: 150, opposite_height: 110, origin: [0, 0, 0], max_edge: 10,
     # The opposite crest (x = 193.6 m) is not the end of the world: a 200 m plateau beyond it
     # catches the blocks that overtop it (without it they fall for ever; docs/terrain.md "Plateaus").
     opposite_plateau_length: 200}
  # The river's two ends are walls for the blocks too (DESIGN.md §3.2; docs/contact.md "Session 14").
  - {type: plane, point: [121.6, 0, 75], normal: [0, 1, 0], half_length_u: 272, half_length_v: 75, max_edge: 10,
     water_solid: false}
  - {type: plane, point: [121.6, 150, 75], normal: [0, -1, 0], half_length_u: 272, half_length_v: 75, max_edge: 10,
     water_solid: false}
  # The model's far boundary: a wall closing the plateau's end (x = 393.6 m, z = 100-220 m). The
  # bed impact launches the top layers of a finely fractured rock over the opposite crest at up to
  # 50-77 m/s (docs/validation.md, session 18), faster than any plateau of sensible length can stop
  # (v^2 / (2 mu g) = 640 m at 50 m/s); without the wall they fall off its end and the end-state
  # metrics measure their free fall. The wall stands for the rising ground beyond the ridge.
  - {type: plane, point: [393.6, 75, 160], normal: [-1, 0, 0], half_length_u: 75, half_length_v: 60, max_edge: 10,
     water_solid: false}
contact:
  penalty_factor: 0.1           # LS-DYNA's default; above ~0.2 undamped resting contacts chatter unstably (docs/contact.md)
  friction_block_block: 0.2     # DESIGN.md §2.4: mu = 0.2 for blocks, slopes and broken planes
  friction_block_terrain: 0.2
  restitution_block_block: 0.5  # rock impacts are inelastic; also damps the contact chatter of resting blocks
  restitution_block_terrain: 0.5
