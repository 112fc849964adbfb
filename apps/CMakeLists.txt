add_executable(sprat
  sprat.cpp
  commands.cpp
  bench.cpp
  signals.cpp
)
target_link_libraries(sprat PRIVATE sprat_lib CLI11::CLI11 fmt::fmt sprat_warnings)
set_target_properties(sprat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
