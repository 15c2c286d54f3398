# River blocking (issue #7, DESIGN.md §3.2): the study's disaster chain — a 25 m source cube cut by
# k planes per axis into (k+1)^3 blocks bonded by cohesive planes, released on the 45° source slope
# of the valley, running 150 m down into the still 10 m deep river, raising impulse waves and
# piling up into a landslide dam. Every dimension of the reconstruction is a parameter here:
#   valley (terrain): source slope 45° rising to z = 150 m, bed z = 0 for 0 <= x <= 2.68 m, opposite
#     slope 30° rising to z = 110 m (100 m above the water), 150 m along the river (+y); the two
#     river ends are walls (euler.boundaries y_min/y_max; `open` for the comparison);
#   river: water below z = 10 m (30 m wide at the water line: banks at x = -10 m and x = 20 m);
#   source cube: base centred 150 m along the slope above the source bank (x = -10 m), i.e. base
#     centre (-116.07, 75, 116.07) m and cube centre 12.5 m further along the slope normal
#     (sin 45°, 0, cos 45°): (-107.23, 75, 124.91) m, rotated 45° about y (docs in
#     cases/dry_avalanche_k9.yaml); k = 4 here, the sweep (scripts/sweep) sets k = 0, 1, 4, 9, 14, 19.
#   Euler grid: h = 1 m over the river and both slopes up to z = 116 m (>= 100 m above the water)
#     and x from -112 m (source slope at z = 112 m) to 196 m (opposite slope at z = 112 m):
#     308 x 150 x 118 = 5.45 million cells, nearly all void or terrain (active tiles: docs/euler.md).
# Material and contact parameters: DESIGN.md §2.1–2.4 (rock E = 10 GPa, rho = 2500; water
# rho0 = 1000, c0 = 1500; mu = 0.2 everywhere; cohesive planes at their defaults, docs/cohesive.md).
# The source settles under a 1 s gravity ramp with kinetic damping before it is released
# (lagrange.equilibrium, docs/cohesive.md "Initial equilibrium").
case:
  name: river_blocking
  description: "25 m source cube, k = 4, on the 45 degree slope, into the 10 m deep river (DESIGN.md 3.2), 30 s"
time:
  end_time: 30.0
output:
  history_interval: 0.05
  field_interval: 0.5
  checkpoint_wall_interval: 600   # s of wall time
euler:
  origin: [-112, 0, -2]
  cells: [308, 150, 118]
  h: 1.0
  samples: 4
  # Isolated mist below 1e-6 of a cell (8 cm3 at h = 2 m) is removed and booked (docs/euler.md
  # "Traces"): the spray's numerical wisps otherwise keep most of the valley's tiles active.
  trace_cutoff: 1.0e-6
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: below, level: 10.0}
  gauges:
    - {name: upstream, x: 5.5, y: 1.5}
    - {name: impact, x: 5.5, y: 75.5}
    - {name: downstream, x: 5.5, y: 148.5}
    - {name: opposite_bank, x: 18.5, y: 75.5}
lagrange:
  materials:
    - {name: rock, E: 1.0e10, nu: 0.25, rho: 2500}   # nu = 0.25 is an assumption (DESIGN.md §2.2)
  equilibrium: {gravity_ramp: 1.0, damping: 2.0}
  source_rock:
    - {name: source, material: rock, size: [25, 25, 25], center: [-107.2317, 75, 124.9117], rotation: [0, 45, 0], k: 4, m: 1}
terrain:
  - {type: valley, source_angle_deg: 45, opposite_angle_deg: 30, bed_width: 2.68, river_length: 150,
     source_height: 150, opposite_height: 110, origin: [0, 0, 0], max_edge: 10,
     # The opposite crest (x = 193.6 m) is not the end of the world: a 200 m plateau beyond it
     # catches the blocks that overtop it (without it they fall for ever; docs/terrain.md "Plateaus").
     opposite_plateau_length: 200}
  # The river's two ends are walls (DESIGN.md §3.2): for the water they are the grid's y walls, for the
  # blocks these two planes across the valley section (not part of the water's solid: water_solid
  # false, docs/terrain.md). Without them blocks carried along the river fall off the model.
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
  penalty_factor: 0.1
  friction_block_block: 0.2     # DESIGN.md §2.4
  friction_block_terrain: 0.2
  restitution_block_block: 0.5  # rock impacts are inelastic; damps the chatter of resting blocks (docs/contact.md)
  restitution_block_terrain: 0.5
coupling:
  penalty_factor: 0.1
  damping_ratio: 0.5
  points_per_cell: 2
# Run metrics (docs/outputs.md): wave height over the still river's surface, outside the reach the
# cube enters (y = 50–100 m) and 5 m around the blocks in the water; arrival at the river's two
# ends; the landslide dam over the river between the water-line banks (x = -10 m and
# x = 2.68 + 10/tan 30° = 20.0 m).
metrics:
  wave:
    still_level: 10.0
    arrival_threshold: 0.05
    splash_zone: {x_min: -12, x_max: 22, y_min: 50, y_max: 100}
    splash_margin: 5.0
  dam: {x_min: -10, x_max: 20.0, y_min: 0, y_max: 150, bed_z: 0, bin: 1}
