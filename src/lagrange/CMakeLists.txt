add_library(rb_lagrange STATIC hex8.cpp block_mesh.cpp solids.cpp solids_checkpoint.cpp cohesive.cpp terrain.cpp dam_metrics.cpp)
target_link_libraries(rb_lagrange PUBLIC rb_core Eigen3::Eigen PRIVATE rb_warnings)
