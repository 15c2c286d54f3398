# Figure-of-merit runs (not part of ctest): cmake --build build --target benchmarks
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE rb_coupling rb_lagrange rb_euler benchmark::benchmark PkgConfig::PETSC rb_warnings)
add_custom_target(benchmarks COMMAND bench_kernels --benchmark_counters_tabular=true DEPENDS bench_kernels
                  COMMENT "Running the kernel benchmarks")
