# VTK and HDF5 headers stay inside this library's .cpp files.
add_library(rb_io STATIC atomic_file.cpp h5_util.cpp time_history.cpp field_output.cpp run_outputs.cpp run_summary.cpp terrain_files.cpp
            checkpoint.cpp)
target_link_libraries(rb_io PUBLIC rb_core rb_lagrange PRIVATE ${VTK_LIBRARIES} rb_warnings)
target_include_directories(rb_io PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(rb_io PUBLIC ${HDF5_C_LIBRARIES})
target_compile_definitions(rb_io PUBLIC ${HDF5_C_DEFINITIONS})
vtk_module_autoinit(TARGETS rb_io MODULES ${VTK_LIBRARIES})
