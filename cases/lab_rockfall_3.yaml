# Laboratory rockfall (DESIGN.md §3.4, issue #7 item 4): an assembly of 3^3 = 27 granite cubes of 0.1 m
# side (0.3 m x 0.3 m x 0.3 m, no cohesion: each cube its own block) released at rest on the 35° slope of
# the chute (slope 4 m long, then a horizontal run-out 10 m long widening from 2 m to 6 m; docs/terrain.md).
# The experiment releases the cubes from a box at the top of the slope; here the assembly rests on the
# slope at t = 0 (no box, no gate: docs/validation.md, "Laboratory rockfall"). Since tan 35° = 0.700 >
# mu = 0.63 it starts sliding at once, at g (sin 35° - 0.63 cos 35°) = 0.564 m/s^2 while rigid.
# Placement: the chute's slope break is at the origin and the slope rises towards -x, a point s metres
# up the slope is (-s cos 35°, 0, s sin 35°), its normal n = (sin 35°, 0, cos 35°). The assembly's rear
# (upslope) face is s = 3.9 m up the slope (0.1 m below its top edge), its front (downslope) face
# s = 3.6 m, its base on the slope: centre = P(s = 3.75 m) + (0.3/2 m) n
# = (-2.985784, 0, 2.273784) m; rotated 35° about y so that its base lies on the slope.
# Granite: rho = 2540 kg/m^3 (study); E and nu are not given. DESIGN.md §3.4 assumes E = 50 GPa, nu = 0.25 and
# allows a lower E for a larger step if its effect on the run-out is shown small: these cases use
# E = 5 GPa (a 3.2x longer step); lab_rockfall_3_E50GPa.yaml is the 3^3 case at 50 GPa, the check
# (docs/validation.md). The cubes stay nearly rigid either way (static strain rho g H / E < 1e-5).
# Contact: kinetic friction 0.63, restitution 0.37 block-block and 0.40 block-slab (study); penalty
# factor 0.05, the value at which the contact damping gives its restitution to a few per cent
# (docs/contact.md, "Restitution needs a resolved contact").
# Run and post-process: validation/lab_rockfall/run.sh (results in docs/validation.md).
case:
  name: lab_rockfall_3
  description: "3^3 granite cubes of 0.1 m released at rest on the 35 degree chute (DESIGN.md 3.4), no water, no cohesion"
time:
  end_time: 8.0
output:
  history_interval: 0.01
  field_interval: 0.5
lagrange:
  materials:
    - {name: granite, E: 5.0e9, nu: 0.25, rho: 2540}    # E lowered from the assumed 50 GPa for a 3.2x longer step; nu assumed
  source_rock:
    - {name: assembly, material: granite, size: [0.3, 0.3, 0.3], center: [-2.985784, 0, 2.273784], rotation: [0, 35, 0],
       k: 2, m: 1, cohesion: false}
terrain:
  - {type: chute, angle_deg: 35, slope_length: 4, runout_length: 10, width_slope: 2, width_runout_end: 6,
     origin: [0, 0, 0],
     ground_margin: 3,   # the test site's ground around the run-out area (DESIGN.md 3.4 does not bound it): cubes leaving the area keep running on it
     hillside: true}     # the hill beside the slabs, at the slope's angle (docs/terrain.md "Hillside"): cubes leaving the slope sideways stay in the model
contact:
  penalty_factor: 0.05
  friction_block_block: 0.63
  friction_block_terrain: 0.63
  restitution_block_block: 0.37
  restitution_block_terrain: 0.40
