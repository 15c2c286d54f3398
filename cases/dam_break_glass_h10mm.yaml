# Dam break with the elastic glass tank (DESIGN.md §3.1, issue #6 item 4), h = 10 mm.
# The rigid-tank twin is cases/dam_break_c1500_h10mm.yaml (interior 0.584 m = 58 cells of
# h = 0.584/58 m); here the side walls are Lagrangian glass plates, 2 h = 0.0201 m thick (the
# study's 0.02 m to the cell), E = 78.5 GPa, nu = 0.3, rho = 1800 kg/m^3, clamped at their feet
# (fixed_faces z_min) on the grid's free-slip floor, which stands for the tank's floor resting
# on its table (docs/validation.md "Elastic glass tank"). The grid reaches one cell beyond each
# wall; the water meets the walls through the penalty coupling (docs/coupling.md), the glass
# friction 0.001 of DESIGN.md is the coupling's free slip (it has no tangential force).
case:
  name: dam_break_glass_h10mm
  description: "Koshizuka & Oka (1996) water column collapse, elastic glass side walls, h = 0.584/58 m, c0 = 1500 m/s"
time:
  end_time: 0.3            # s; the comparison window ends at T = 3.0, t = 0.259 s
output:
  history_interval: 0.0025
  field_interval: 0.05
euler:
  origin: [-0.03020689655172414, 0, 0]   # 3 cells to the left of the tank's inner wall at x = 0
  cells: [64, 4, 60]                    # 0.584 m + 2 x (2 wall cells + 1 cell outside); 60 cells high
  h: 0.01006896551724138
  material: {rho0: 1000, c0: 1500, s: 0, gamma0: 0, viscosity: 0.001}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.04027586206896552, 0.292]}
lagrange:
  materials:
    - {name: glass, E: 78.5e9, nu: 0.3, rho: 1800}
  structures:
    - name: wall_left
      material: glass
      min: [-0.02013793103448276, 0, 0]
      max: [0, 0.04027586206896552, 0.584]
      cells: [1, 2, 29]
      fixed_faces: {z_min: true}
    - name: wall_right
      material: glass
      min: [0.584, 0, 0]
      max: [0.6041379310344828, 0.04027586206896552, 0.584]
      cells: [1, 2, 29]
      fixed_faces: {z_min: true}
