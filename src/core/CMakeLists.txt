configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/version.hpp @ONLY)
add_library(rb_core STATIC error.cpp schema.cpp case.cpp ledger.cpp history.cpp driver.cpp log.cpp stop_signal.cpp)
target_include_directories(rb_core PUBLIC ${RB_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rb_core PUBLIC MPI::MPI_CXX yaml-cpp spdlog::spdlog fmt::fmt PRIVATE rb_warnings)
