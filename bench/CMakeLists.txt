find_package(benchmark REQUIRED)

# Google Benchmark micro-benchmarks of the narrow-phase kernels.
add_executable(bench_clipping bench_clipping.cpp)
target_link_libraries(bench_clipping PRIVATE sprat_lib benchmark::benchmark sprat_warnings)
# What each optional part of the contact law (friction, damping) costs.
add_executable(bench_features bench_features.cpp)
target_link_libraries(bench_features PRIVATE sprat_lib benchmark::benchmark OpenMP::OpenMP_CXX sprat_warnings)
# The broad phase's backends (cell list, FCL's AABB tree, every pair).
add_executable(bench_broad_phase bench_broad_phase.cpp)
target_link_libraries(bench_broad_phase PRIVATE sprat_lib benchmark::benchmark sprat_warnings)
