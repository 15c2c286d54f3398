# Dry rock avalanche (issue #4, DESIGN.md §3.2 without water): the study's 25 m source cube cut by
# k = 9 planes per axis into 1000 separate 2.5 m blocks (no cohesion: each block its own body,
# in contact with its neighbours), released at rest on the 45° source slope of the river valley,
# 30 s. Geometry of the reconstruction (docs/terrain.md, valley defaults): the bed z = 0 for
# 0 <= x <= 2.68 m, the source slope rising towards -x (z = -x), the river along +y over 150 m.
# The cube's base is centred 150 m along the slope above the river bank (the 10 m water line at
# x = -10 m): base centre (-116.07, 75, 116.07) m, the cube centre 12.5 m further along the slope
# normal (sin 45°, 0, cos 45°): (-107.23, 75, 124.91) m; rotated 45° about y so its base lies on
# the slope. Check of the reconstruction (DESIGN.md §3.2): at mu = 0.2 a block slides at
# g (sin 45° - 0.2 cos 45°) = 5.55 m/s² and covers the 150 m in about 7.4 s.
# Session 2 fixed the instability of the packed cube (docs/contact.md, "Dry avalanche");
# run time and results there, with the two defects that remain (energy balance after break-up,
# blocks leaving the valley through its open ends).
case:
  name: dry_avalanche_k9
  description: "1000 separate 2.5 m blocks (k = 9, no cohesion) on the 45 degree source slope of the valley, no water, 30 s"
time:
  end_time: 30.0
output:
  history_interval: 0.05
  field_interval: 0.5
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}   # nu = 0.25 is an assumption (DESIGN.md §2.2)
  source_rock:
    - {name: source, material: rock, size: [25, 25, 25], center: [-107.2317, 75, 124.9117], rotation: [0, 45, 0], k: 9, m: 1,
       cohesion: false}   # separate blocks (the planes' cohesion is on by default: docs/cohesive.md)
terrain:
  - {type: valley, source_angle_deg: 45, opposite_angle_deg: 30, bed_width: 2.68, river_length: 150,
     source_height: 150, opposite_height: 110, origin: [0, 0, 0], max_edge: 10,
     # The opposite crest (x = 193.6 m) is not the end of the world: a 200 m plateau beyond it
     # catches the blocks that overtop it (without it they fall for ever; docs/terrain.md "Plateaus").
     opposite_plateau_length: 200}
  # The river's two ends are walls (DESIGN.md §3.2), for the blocks as well: vertical planes across
  # the whole valley section (x from -150 to 193 m, z from 0 to 150 m) at y = 0 and y = 150 m. Without
  # them 9 % of the blocks leave the valley along the river and fall freely below the terrain
  # (docs/contact.md, "Session 14").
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
