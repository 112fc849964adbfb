find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so each part can be built and run alone.
function(sprat_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE sprat_lib GTest::gtest_main sprat_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "SPRAT_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data")
endfunction()

sprat_test(test_polygon)
sprat_test(test_clipping)
sprat_test(test_separation)
sprat_test(test_vertex_cache)
sprat_test(test_sincos)
target_link_libraries(test_clipping PRIVATE CGAL::CGAL)
target_link_libraries(test_separation PRIVATE CGAL::CGAL)
# The exact reference (CGAL's Boolean operations) trips UBSan's vptr check in
# CGAL's Arrangement_2 iterators, a known false positive (CGAL issues #7484,
# #9140): that check is off for this test only.
if(SPRAT_SANITIZE)
  target_compile_options(test_clipping PRIVATE -fno-sanitize=vptr)
  target_compile_options(test_separation PRIVATE -fno-sanitize=vptr)
endif()
sprat_test(test_voronoi)
sprat_test(test_gear)
sprat_test(test_verlet)
sprat_test(test_broad_phase)
sprat_test(test_narrow_phase_only)
sprat_test(test_block_balance)
sprat_test(test_thread_choice)
target_compile_definitions(test_verlet PRIVATE SPRAT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
sprat_test(test_scene)
sprat_test(test_contact)
sprat_test(test_spheropolygon)
sprat_test(test_tangential)
sprat_test(test_experiment)
sprat_test(test_energy)
sprat_test(test_energy_events)
sprat_test(test_stability)
sprat_test(test_stress)
sprat_test(test_dependencies)
sprat_test(test_bad_input)
target_link_libraries(test_dependencies PRIVATE fcl SUNDIALS::cvode SUNDIALS::nvecserial)
add_dependencies(test_experiment sprat)
target_compile_definitions(test_experiment PRIVATE SPRAT_BINARY="$<TARGET_FILE:sprat>"
                           SPRAT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
sprat_test(test_cvode)
sprat_test(test_threads)
sprat_test(test_spin_barrier)
sprat_test(test_zero_strength)
sprat_test(test_feature_lists)
sprat_test(test_allocation)
sprat_test(test_bench_speed)
target_link_libraries(test_threads PRIVATE OpenMP::OpenMP_CXX)
target_compile_definitions(test_cvode PRIVATE SPRAT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
sprat_test(test_micromechanics)
target_compile_definitions(test_micromechanics PRIVATE SPRAT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The ParaView files read back by a real VTK reader (Debian's python3-vtk9,
# so Debian's python, not a pyenv one); skipped (77) when the module is missing.
find_program(SPRAT_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SPRAT_DEBIAN_PYTHON)
  add_test(NAME vtk_readback
           COMMAND ${SPRAT_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vtk_readback.py $<TARGET_FILE:sprat>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/small.toml ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback)
  set_tests_properties(vtk_readback PROPERTIES SKIP_RETURN_CODE 77)
  # The report's cross-case rates share one window of cycles (synthetic cases, seconds).
  add_test(NAME report_windows
           COMMAND ${SPRAT_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report_windows.py
                   ${CMAKE_CURRENT_BINARY_DIR}/report_windows)
endif()

# The paper-figure validation runner's quick profile (validation/run via
# validation/check_quick): 100 grains, both laws, minutes. Label `validation`
# (`ctest -LE validation` leaves it out); not under the sanitizers (hours).
if(NOT SPRAT_SANITIZE)
  add_test(NAME validation_quick
           COMMAND ${PROJECT_SOURCE_DIR}/validation/check_quick --sprat $<TARGET_FILE:sprat> --jobs 2)
  set_tests_properties(validation_quick PROPERTIES LABELS validation TIMEOUT 900 PROCESSORS 2)
endif()
# The exact predicates' filters and the double-double refinement in
# lib/geometry/clipping.cpp bound the rounding of each operation as written,
# so no product there may be fused into an add. -ffp-contract=off stops GCC
# from fusing scalar code, but GCC 12's SLP vectoriser still turns the two
# lanes of a rotation (a·x − b·y, b·x + a·y) into one vfmaddsub (found
# 2026-12-23 in Particles' rotations). So the object is disassembled: only
# std::fma's scalar instructions (vf…sd) may appear in it, no packed one
# (vf…pd/ps). If a vectorised std::fma is ever meant, say so here.
find_program(SPRAT_OBJDUMP objdump)
if(SPRAT_OBJDUMP AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_test(NAME clipping_has_no_packed_fma
           COMMAND sh -c "! '${SPRAT_OBJDUMP}' -d \"$0\" | grep -E 'vfn?m(add|sub)[a-z]*[0-9]+p[sd]'"
                   "$<FILTER:$<TARGET_OBJECTS:sprat_core>,INCLUDE,clipping>")
endif()
sprat_test(test_checkpoint)
# Checkpoints end to end with the real binary: runs killed (SIGKILL) at random
# moments and resumed give byte-identical results, for both laws × gear5,
# verlet, cvode_adams; signals, damaged checkpoints, a full disk.
add_test(NAME kill_and_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_and_resume.py $<TARGET_FILE:sprat>
         ${CMAKE_CURRENT_BINARY_DIR}/kill_and_resume)
