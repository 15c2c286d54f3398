add_library(rb_app STATIC summary.cpp terrain_setup.cpp)
target_link_libraries(rb_app PUBLIC rb_coupling rb_io PRIVATE rb_warnings)

add_executable(riverblock main.cpp)
target_link_libraries(riverblock PRIVATE rb_app rb_coupling rb_io rb_euler rb_lagrange CLI11::CLI11 PkgConfig::PETSC rb_warnings)
install(TARGETS riverblock)
