# riverblock fuzz targets (libFuzzer) — a stand-alone project, not part of the default build
# (that one uses g++; libFuzzer needs clang). scripts/fuzz.sh configures it:
#   cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14
# Each target compiles the few riverblock sources its reader needs with the same flags as the
# target (ASan + UBSan + libFuzzer coverage); the Debian libraries (yaml-cpp, fmt, VTK) stay
# uninstrumented. docs/robustness.md says what each target covers.
cmake_minimum_required(VERSION 3.20)
project(riverblock_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
get_filename_component(RB_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOGeometry)

set(RB_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The readers under test, instrumented for coverage (fuzzer-no-link) and the sanitizers.
add_library(rb_fuzz_readers STATIC
            ${RB_ROOT}/src/core/error.cpp ${RB_ROOT}/src/core/schema.cpp ${RB_ROOT}/src/core/case.cpp
            ${RB_ROOT}/src/lagrange/terrain.cpp)
target_include_directories(rb_fuzz_readers PUBLIC ${RB_ROOT}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(rb_fuzz_readers PUBLIC ${RB_FUZZ_SAN} -fsanitize=fuzzer-no-link)
target_link_options(rb_fuzz_readers PUBLIC ${RB_FUZZ_SAN})
target_link_libraries(rb_fuzz_readers PUBLIC yaml-cpp fmt::fmt)

# The VTK wrapper for STL / OBJ (io/terrain_files.cpp) on top of them.
add_library(rb_fuzz_terrain_files STATIC ${RB_ROOT}/src/io/terrain_files.cpp)
target_link_libraries(rb_fuzz_terrain_files PUBLIC rb_fuzz_readers PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS rb_fuzz_terrain_files MODULES ${VTK_LIBRARIES})

function(rb_fuzz_target name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE RB_SOURCE_DIR="${RB_ROOT}")
  target_link_libraries(${name} PRIVATE ${F_LIBS})
endfunction()

rb_fuzz_target(fuzz_case_loader LIBS rb_fuzz_readers)
rb_fuzz_target(fuzz_esri_ascii LIBS rb_fuzz_readers)
rb_fuzz_target(fuzz_stl_check LIBS rb_fuzz_readers)
rb_fuzz_target(fuzz_terrain_file LIBS rb_fuzz_terrain_files)
