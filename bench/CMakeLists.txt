find_package(benchmark REQUIRED)

# Google Benchmark micro-benchmarks of the narrow-phase kernels.
add_executable(bench_clipping bench_clipping.cpp)
target_link_libraries(bench_clipping PRIVATE sprat_lib benchmark::benchmark sprat_warnings)
