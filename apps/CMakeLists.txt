add_executable(sprat
  sprat.cpp
  commands.cpp
  bench.cpp
  signals.cpp
)
# build_info.hpp: the version, compiler, build type and instruction set
# (SPRAT_MARCH_SHOWN: the top-level CMakeLists.txt).
configure_file(build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.hpp @ONLY)
target_include_directories(sprat PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(sprat PRIVATE sprat_lib CLI11::CLI11 fmt::fmt sprat_warnings)
set_target_properties(sprat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
