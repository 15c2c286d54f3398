# riverblock tests: tests/<module>/test_<unit>.cpp mirror src/. Fast physics and property tests;
# long runs live in validation/, figures of merit in benchmarks/.
find_package(GTest REQUIRED)
include(GoogleTest)

set(RB_MPIEXEC ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe)

# MPI-aware GoogleTest main (PETSc/MPI initialised once; rank 0 prints).
add_library(rb_test_main STATIC support/mpi_test_main.cpp)
target_link_libraries(rb_test_main PUBLIC GTest::gtest PkgConfig::PETSC MPI::MPI_CXX)

# rb_test(NAME SOURCES... LIBS ... [RANKS n...])
function(rb_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;RANKS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} rb_test_main rb_warnings)
  target_compile_definitions(${name} PRIVATE RB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             RB_SOURCE_DIR="${RB_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  foreach(n IN LISTS T_RANKS)
    add_test(NAME ${name}.np${n} COMMAND ${RB_MPIEXEC} -n ${n} $<TARGET_FILE:${name}>)
    set_tests_properties(${name}.np${n} PROPERTIES PROCESSORS ${n})
  endforeach()
endfunction()

rb_test(test_case SOURCES core/test_case.cpp LIBS rb_core)
rb_test(test_driver SOURCES core/test_driver.cpp LIBS rb_core rb_io RANKS 2)
rb_test(test_outputs SOURCES io/test_outputs.cpp LIBS rb_io VTK::IOXML VTK::IOParallelXML VTK::CommonDataModel RANKS 2 3)
rb_test(test_eos SOURCES euler/test_eos.cpp LIBS rb_euler)
rb_test(test_plic SOURCES euler/test_plic.cpp LIBS rb_euler)
rb_test(test_moving_solid_closure SOURCES euler/test_moving_solid_closure.cpp LIBS rb_euler)
rb_test(test_decomposition SOURCES euler/test_decomposition.cpp LIBS rb_euler)
rb_test(test_water_grid SOURCES euler/test_water_grid.cpp LIBS rb_euler RANKS 2 4)
rb_test(test_water_solver SOURCES euler/test_water_solver.cpp LIBS rb_euler RANKS 2)
# The rank-count invariance of a dam break also on 4 ranks (only that test: 4 ranks on 2 cores are slow).
add_test(NAME test_water_solver.np4.rank_count
         COMMAND ${RB_MPIEXEC} -n 4 $<TARGET_FILE:test_water_solver> --gtest_filter=*RankCount*)
set_tests_properties(test_water_solver.np4.rank_count PROPERTIES PROCESSORS 4)
rb_test(test_wave_metrics SOURCES euler/test_wave_metrics.cpp LIBS rb_euler RANKS 2)
rb_test(test_dam_metrics SOURCES lagrange/test_dam_metrics.cpp LIBS rb_lagrange RANKS 2)
rb_test(test_run_summary SOURCES io/test_run_summary.cpp LIBS rb_io)
rb_test(test_hex8 SOURCES lagrange/test_hex8.cpp LIBS rb_lagrange)
rb_test(test_block_mesh SOURCES lagrange/test_block_mesh.cpp LIBS rb_lagrange)
rb_test(test_solids SOURCES lagrange/test_solids.cpp LIBS rb_lagrange rb_io RANKS 2)
rb_test(test_terrain SOURCES lagrange/test_terrain.cpp LIBS rb_lagrange)
rb_test(test_terrain_files SOURCES io/test_terrain_files.cpp LIBS rb_io VTK::IOXML VTK::CommonDataModel)
rb_test(test_checkpoint SOURCES io/test_checkpoint.cpp LIBS rb_app rb_io rb_coupling rb_euler rb_lagrange RANKS 2)
rb_test(test_contact SOURCES coupling/test_contact.cpp LIBS rb_coupling RANKS 2)
rb_test(test_cohesive SOURCES lagrange/test_cohesive.cpp LIBS rb_coupling rb_io RANKS 2)
rb_test(test_numerical_faults SOURCES coupling/test_numerical_faults.cpp LIBS rb_app rb_coupling rb_io RANKS 2)
vtk_module_autoinit(TARGETS test_outputs test_terrain_files test_checkpoint test_cohesive test_numerical_faults
                    MODULES ${VTK_LIBRARIES})

# The command line: every shipped case passes `riverblock check`; every broken case in the
# corpus fails with exit code 2 and its expected one-line message; run works under mpirun.
file(GLOB RB_CASES ${RB_SOURCE_DIR}/cases/*.yaml)
foreach(c IN LISTS RB_CASES)
  get_filename_component(n ${c} NAME_WE)
  add_test(NAME cli.check.${n} COMMAND riverblock check ${c})
endforeach()
file(GLOB RB_BAD_CASES ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_cases/*.yaml)
foreach(c IN LISTS RB_BAD_CASES)
  get_filename_component(n ${c} NAME_WE)
  add_test(NAME cli.bad.${n} COMMAND ${CMAKE_COMMAND} -DRB=$<TARGET_FILE:riverblock> -DCASE=${c}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/app/check_bad_case.cmake)
endforeach()
add_test(NAME cli.version COMMAND riverblock --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^riverblock [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli.help COMMAND riverblock --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "run.*check")
# Argument order: a case file after a PETSc option is an error (it once ran the embedded default
# case silently), and -v after `run` is ours, not PETSc's (it runs the given case).
add_test(NAME cli.run.case_after_petsc_option
         COMMAND riverblock run -ksp_type cg ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep/blocks_slope_tiny.yaml)
set_tests_properties(cli.run.case_after_petsc_option PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.run.case_after_petsc_option_message
         COMMAND riverblock run -ksp_type cg ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep/blocks_slope_tiny.yaml)
set_tests_properties(cli.run.case_after_petsc_option_message PROPERTIES PASS_REGULAR_EXPRESSION "give the case file first")
add_test(NAME cli.run.verbose_after_run
         COMMAND riverblock run -v ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep/blocks_slope_tiny.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_verbose)
set_tests_properties(cli.run.verbose_after_run PROPERTIES PASS_REGULAR_EXPRESSION "case 'sweep_blocks_slope'")
add_test(NAME cli.default_run.np2
         COMMAND ${CMAKE_COMMAND} -DRB=$<TARGET_FILE:riverblock> "-DMPIEXEC=${RB_MPIEXEC}" -DNP=2
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_default_np2 -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_default.cmake)
set_tests_properties(cli.default_run.np2 PROPERTIES PROCESSORS 2)
add_test(NAME cli.default_run.np1
         COMMAND ${CMAKE_COMMAND} -DRB=$<TARGET_FILE:riverblock> -DNP=1
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_default_np1 -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_default.cmake)
# Checkpoint and restart from the command line (tests/app/checkpoint_cli.sh): a run killed with
# kill -9 and restarted, a run stopped by SIGTERM and resumed with the command it logs — both
# bitwise equal to an uninterrupted run — and damaged checkpoints or another case refused.
set(RB_CKPT_CASE ${CMAKE_CURRENT_SOURCE_DIR}/data/checkpoint/dam_break_small.yaml)
foreach(mode kill9 sigterm sigint refuse)
  add_test(NAME cli.checkpoint.${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh ${mode} $<TARGET_FILE:riverblock>
                   ${RB_CKPT_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_${mode})
endforeach()
foreach(mode kill9 sigterm)
  add_test(NAME cli.checkpoint.${mode}.np2
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh ${mode} $<TARGET_FILE:riverblock>
                   ${RB_CKPT_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_${mode}_np2 2 ${RB_MPIEXEC})
  set_tests_properties(cli.checkpoint.${mode}.np2 PROPERTIES PROCESSORS 2)
endforeach()
# The same kill -9 restart for a dam break against an elastic wall (lagrange.structures: its
# support impulse and the structures' energies restart bitwise), on 1 and 2 ranks.
set(RB_CKPT_TANK_CASE ${CMAKE_CURRENT_SOURCE_DIR}/data/checkpoint/tank_small.yaml)
add_test(NAME cli.checkpoint.tank_kill9
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh kill9 $<TARGET_FILE:riverblock>
                 ${RB_CKPT_TANK_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_tank_kill9)
add_test(NAME cli.checkpoint.tank_kill9.np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh kill9 $<TARGET_FILE:riverblock>
                 ${RB_CKPT_TANK_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_tank_kill9_np2 2 ${RB_MPIEXEC})
set_tests_properties(cli.checkpoint.tank_kill9.np2 PROPERTIES PROCESSORS 2)
# The same kill -9 and SIGTERM restarts for a dry case with block-block and block-terrain contact.
set(RB_CKPT_CONTACT_CASE ${CMAKE_CURRENT_SOURCE_DIR}/data/checkpoint/blocks_slope_small.yaml)
foreach(mode kill9 sigterm)
  add_test(NAME cli.checkpoint.contact_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh ${mode} $<TARGET_FILE:riverblock>
                   ${RB_CKPT_CONTACT_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_contact_${mode})
endforeach()
add_test(NAME cli.checkpoint.contact_kill9.np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh kill9 $<TARGET_FILE:riverblock>
                 ${RB_CKPT_CONTACT_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_contact_kill9_np2 2 ${RB_MPIEXEC})
set_tests_properties(cli.checkpoint.contact_kill9.np2 PROPERTIES PROCESSORS 2)
# A 2-rank checkpoint of the session-15 format (pairs across the ranks evaluated on both) restarts
# with each pair's points on one rank.
add_test(NAME cli.checkpoint.session15_np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/old_checkpoint_cli.sh $<TARGET_FILE:riverblock> ${RB_CKPT_CONTACT_CASE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/checkpoint/blocks_slope_small_np2_session15.h5
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_session15_np2 ${RB_MPIEXEC})
set_tests_properties(cli.checkpoint.session15_np2 PROPERTIES PROCESSORS 2)
# The same blocks bonded by weak cohesive planes that break across the checkpoint, owned by 2 ranks.
add_test(NAME cli.checkpoint.bonded_kill9.np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/checkpoint_cli.sh kill9 $<TARGET_FILE:riverblock>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/checkpoint/blocks_slope_small_bonded.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_checkpoint_bonded_kill9_np2 2 ${RB_MPIEXEC})
set_tests_properties(cli.checkpoint.bonded_kill9.np2 PROPERTIES PROCESSORS 2)
# Numerical faults from the command line (tests/app/fault_cli.sh, docs/robustness.md): a step
# forced beyond the stable bound (--inject-unstable-step) blows up the water and inverts an
# element of the blocks; a block pressed through another stops the contact. Each run exits with 3
# and a one-line diagnostic naming the module, where and when; its last checkpoint restarts.
add_test(NAME cli.fault.euler_unstable_step
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fault_cli.sh inject $<TARGET_FILE:riverblock> ${RB_CKPT_CASE}
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_fault_euler euler 120:10)
# The injected instability must blow up before the next checkpoint (step 600), or the restart
# starts from a state the injection has already disturbed and cannot match the undisturbed run.
# At 10 x the stable step the blocks blew up at step 519 until session 7 and at 683 with its
# contact (which resists the unstable steps longer); at 30 x they blow up at step 504.
add_test(NAME cli.fault.lagrange_unstable_step
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fault_cli.sh inject $<TARGET_FILE:riverblock>
                 ${RB_CKPT_CONTACT_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_fault_lagrange lagrange 500:30)
add_test(NAME cli.fault.contact_penetration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fault_cli.sh physical $<TARGET_FILE:riverblock>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/faults/block_into_block.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_fault_contact contact)
# The case-file reference in docs/ is generated from the schema: it must never drift.
add_test(NAME docs.case_reference_current
         COMMAND ${CMAKE_COMMAND} -DRB=$<TARGET_FILE:riverblock> -DDOC=${RB_SOURCE_DIR}/docs/case-reference.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/app/check_reference_doc.cmake)
rb_test(test_terrain_cells SOURCES coupling/test_terrain_cells.cpp LIBS rb_app rb_coupling RANKS 2)
rb_test(test_fsi SOURCES coupling/test_fsi.cpp LIBS rb_coupling RANKS 2)
rb_test(test_structures SOURCES coupling/test_structures.cpp LIBS rb_coupling RANKS 2)
# The parameter sweep (scripts/sweep, docs/sweep.md) on a tiny dry case over k = 0, 1
# (tests/app/sweep_cli.sh): the runs, their effective k and the summary table; resume after the
# sweep is killed with kill -9 or stopped by SIGTERM while the second case runs; the emitted
# mpirun loop (2 ranks) and one Slurm array task give runs the sweep then skips.
set(RB_SWEEP_CASE ${CMAKE_CURRENT_SOURCE_DIR}/data/sweep/blocks_slope_tiny.yaml)
foreach(mode basic kill9 sigterm)
  add_test(NAME cli.sweep.${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_cli.sh ${mode} $<TARGET_FILE:riverblock>
                   ${RB_SOURCE_DIR}/scripts/sweep ${RB_SWEEP_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_sweep_${mode})
endforeach()
add_test(NAME cli.sweep.loop.np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_cli.sh loop $<TARGET_FILE:riverblock>
                 ${RB_SOURCE_DIR}/scripts/sweep ${RB_SWEEP_CASE} ${CMAKE_CURRENT_BINARY_DIR}/cli_sweep_loop 2 ${RB_MPIEXEC})
set_tests_properties(cli.sweep.loop.np2 PROPERTIES PROCESSORS 2)
# The run metrics end to end (tests/app/summary_cli.py): summary.json / summary.csv against the
# history, the wave arrival recomputed from its columns, the dam files and their PNGs, and the wave
# columns on 2 ranks against 1.
add_test(NAME cli.summary_metrics
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/summary_cli.py $<TARGET_FILE:riverblock>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/metrics/wave_tank.yaml ${CMAKE_CURRENT_SOURCE_DIR}/data/metrics/blocks_dam.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_summary ${RB_MPIEXEC})
set_tests_properties(cli.summary_metrics PROPERTIES PROCESSORS 2)
# The laboratory rockfall (validation/lab_rockfall, docs/validation.md): its metrics script on a
# synthetic state with a hand-computed answer, and one cube of the case sliding on the chute's 35°
# slope from a case file against g (sin 35° - 0.63 cos 35°) and the script's run-out of its state.
add_test(NAME validation.lab_rockfall.metrics_synthetic
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/test_lab_rockfall_metrics.py
                 ${RB_SOURCE_DIR}/validation/lab_rockfall/metrics.py ${CMAKE_CURRENT_BINARY_DIR}/lab_rockfall_metrics)
# The river run's physical sanity checks (validation/river_blocking/sanity.py, issue #7 item 5) on
# synthetic histories with hand-made answers: a k = 0 slide at g (sin 45° - 0.2 cos 45°) passes, and
# each of four planted faults fails exactly its own check.
add_test(NAME validation.river_blocking.sanity_synthetic
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/test_river_sanity.py
                 ${RB_SOURCE_DIR}/validation/river_blocking/sanity.py ${CMAKE_CURRENT_BINARY_DIR}/river_sanity)
# validation/river_blocking/face_energy.py (where the water's kinetic energy sits, face by face) on a
# short real run: its faces add up to the ledger's Ek_water_J.
add_test(NAME validation.river_blocking.face_energy
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/test_face_energy.py $<TARGET_FILE:riverblock>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/river/slosh45_h2.yaml
                 ${RB_SOURCE_DIR}/validation/river_blocking/face_energy.py ${CMAKE_CURRENT_BINARY_DIR}/face_energy)
add_test(NAME validation.lab_rockfall.single_cube
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/validation/lab_rockfall_single_cube.py $<TARGET_FILE:riverblock>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/lab_rockfall/single_cube_slope.yaml
                 ${RB_SOURCE_DIR}/validation/lab_rockfall/metrics.py ${CMAKE_CURRENT_BINARY_DIR}/lab_rockfall_single_cube)
