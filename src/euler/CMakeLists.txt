add_library(rb_euler STATIC decomposition.cpp eos.cpp plic.cpp remap.cpp water_grid.cpp water_grid_checkpoint.cpp wave_metrics.cpp)
target_link_libraries(rb_euler PUBLIC rb_core PRIVATE PkgConfig::PETSC rb_warnings)
