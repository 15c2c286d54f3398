# riverblock — coupled Eulerian water / Lagrangian rock-block explicit solver.
# Build:  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2
cmake_minimum_required(VERSION 3.20)
project(riverblock VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RB_BUILD_BENCHMARKS "Build the benchmark target (Google Benchmark)" ON)
option(RB_WERROR "Treat warnings in riverblock's own code as errors" OFF)

# ---- sanitizers (docs/robustness.md; scripts/sanitize.sh builds ./build-asan) --------------
# RB_SANITIZE=address: AddressSanitizer + UndefinedBehaviorSanitizer on every target of ours,
# the first UB report fatal. Empty (the default): off. Libraries from Debian stay uninstrumented.
set(RB_SANITIZE "" CACHE STRING "Sanitizers: empty (off) or 'address' (ASan + UBSan)")
set_property(CACHE RB_SANITIZE PROPERTY STRINGS "" address)
if(RB_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(NOT RB_SANITIZE STREQUAL "")
  message(FATAL_ERROR "RB_SANITIZE='${RB_SANITIZE}': expected empty (off) or 'address'")
endif()

# ---- dependencies (all Debian 12 packages; see scripts/setup.sh) -------------
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# PETSc links the Open MPI build of HDF5; use the same one (DESIGN.md §6).
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "riverblock needs the parallel (Open MPI) HDF5: apt-get install libhdf5-openmpi-dev")
endif()
# Only VTK modules that pull in no (serial) HDF5 — VTK's IOHDF would clash with parallel HDF5.
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOGeometry IOXML IOParallelXML ParallelMPI)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)

# ---- warnings for our own targets -------------------------------------------
add_library(rb_warnings INTERFACE)
target_compile_options(rb_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(RB_WERROR)
  target_compile_options(rb_warnings INTERFACE -Werror)
endif()

set(RB_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(src)

if(RB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RB_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  endif()
endif()
