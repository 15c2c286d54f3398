# Dam break with the elastic glass tank (DESIGN.md §3.1, issue #6 item 4), h = 5 mm (the study's cell).
# The rigid-tank twin is cases/dam_break.yaml (interior 117 cells of 5 mm = 0.585 m); here the
# side walls are Lagrangian glass plates 0.02 m thick (DESIGN.md §3.1), E = 78.5 GPa, nu = 0.3,
# rho = 1800 kg/m^3, clamped at their feet (fixed_faces z_min) on the grid's free-slip floor,
# which stands for the tank's floor resting on its table (docs/validation.md "Elastic glass
# tank"). The grid reaches one cell beyond each wall; the water meets the walls through the
# penalty coupling (docs/coupling.md); the glass friction 0.001 of DESIGN.md is the coupling's
# free slip (it has no tangential force).
case:
  name: dam_break_glass
  description: "Koshizuka & Oka (1996) water column collapse, elastic glass side walls, h = 5 mm, c0 = 1500 m/s"
time:
  end_time: 0.3            # s; the comparison window ends at T = 3.0, t = 0.259 s
output:
  history_interval: 0.005  # s
  field_interval: 0.02     # s
euler:
  origin: [-0.025, 0, 0]   # one cell to the left of the left wall's outer face
  cells: [127, 4, 117]     # 0.585 m inside, 2 x 0.02 m of wall, one cell beyond each
  h: 0.005
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.02, 0.292]}
lagrange:
  materials:
    - {name: glass, E: 78.5e9, nu: 0.3, rho: 1800}
  structures:
    - name: wall_left
      material: glass
      min: [-0.02, 0, 0]
      max: [0, 0.02, 0.584]
      cells: [1, 2, 29]      # two elements across the 0.02 m slab (one: the front runs ahead, docs/validation.md)
      fixed_faces: {z_min: true}
    - name: wall_right
      material: glass
      min: [0.585, 0, 0]
      max: [0.605, 0.02, 0.584]
      cells: [1, 2, 29]      # two elements across the 0.02 m slab (one: the front runs ahead, docs/validation.md)
      fixed_faces: {z_min: true}
