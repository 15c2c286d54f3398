# A 3-cell slice (along the river) of the still river of the study's valley (DESIGN.md §3.2) on its own, no blocks: the check that the
# river starts at rest. Valley terrain as in cases/dry_avalanche_k9.yaml (45° source slope, 2.68 m
# bed, 30° opposite slope, 150 m long); water 10 m deep (30 m wide at the water line); Euler cells
# of 1 m covering the river cross-section from x = -12 m to 22 m and 4 m of air above the water.
# The terrain is a static solid of the Euler grid (cut cells, docs/euler.md "Static solid"): the
# water fills only the open part of each cell and starts in discrete hydrostatic balance, so the
# largest speed (u_max_water_m_s) must stay at round-off over the run.
case:
  name: river_still_slice
  description: "Still river in the valley of DESIGN.md 3.2 (10 m deep), terrain cut cells, h = 1 m"
time:
  end_time: 2.0
output:
  history_interval: 0.05
  field_interval: 1.0
euler:
  origin: [-12, 0, -2]
  cells: [34, 3, 16]
  h: 1.0
  samples: 8
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: below, level: 10.0}
  gauges:
    - {name: mid, x: 1.3, y: 1.5}
    - {name: bank, x: -9.5, y: 1.5}
terrain:
  - {type: valley, source_angle_deg: 45, opposite_angle_deg: 30, bed_width: 2.68, river_length: 150,
     source_height: 20, opposite_height: 20, origin: [0, 0, 0], max_edge: 10}
