# The engine, in two layers: sprat_core (geometry, packing, state, I/O,
# integrators) below the contact laws, sprat_lib (the world step, loading,
# measurements) above them. Sources are listed explicitly (no globbing).
add_library(sprat_core STATIC
  geometry/polygon.cpp
  geometry/clipping.cpp
  geometry/separation.cpp
  geometry/spheropolygon.cpp
  geometry/sincos.cpp
  packing/voronoi.cpp
  system/particles.cpp
  system/walls.cpp
  system/contact_table.cpp
  neighbours/feature_lists.cpp
  neighbours/verlet_list.cpp
  neighbours/aabb_tree.cpp
  integrators/gear.cpp
  integrators/verlet.cpp
  integrators/cvode.cpp
  integrators/extrapolation.cpp
  io/scene.cpp
  io/csv.cpp
  io/checkpoint.cpp
)
target_include_directories(sprat_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sprat_core
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE PkgConfig::SLEEF CGAL::CGAL fcl tomlplusplus::tomlplusplus SUNDIALS::cvode SUNDIALS::nvecserial OpenMP::OpenMP_CXX sprat_warnings)

add_library(sprat_lib STATIC
  packing/sample.cpp
  world/world.cpp
  world/block_balance.cpp
  world/thread_choice.cpp
  world/adaptive_step.cpp
  world/event_restart.cpp
  world/world_checkpoint.cpp
  loading/protocol.cpp
  loading/collision.cpp
  measure/measurements.cpp
  measure/energy.cpp
  measure/linear_fit.cpp
  measure/micromechanics.cpp
  io/sample_file.cpp
  io/micro_output.cpp
  io/vtk_files.cpp
  bench/stability.cpp
  bench/accuracy.cpp
  bench/throughput.cpp
  bench/speed.cpp
)
target_link_libraries(sprat_lib
  PUBLIC sprat_core sprat_contact_models
  PRIVATE fcl SUNDIALS::cvode SUNDIALS::nvecserial OpenMP::OpenMP_CXX sprat_warnings)
