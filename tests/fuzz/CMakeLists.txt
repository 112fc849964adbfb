# libFuzzer targets (SPRAT_FUZZ=ON, Clang only; scripts/fuzz builds and runs
# them). The sprat libraries get coverage instrumentation from the top-level
# -fsanitize=fuzzer-no-link; only these executables link libFuzzer's main.
function(sprat_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} sprat_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

sprat_fuzz_target(fuzz_scene sprat_core)
sprat_fuzz_target(fuzz_geometry sprat_contact_models)
sprat_fuzz_target(fuzz_world sprat_lib)
