cmake_minimum_required(VERSION 3.25)
project(sprat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SPRAT_WERROR "Treat warnings as errors" OFF)
option(SPRAT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPRAT_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(SPRAT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer (UB halts)" OFF)
option(SPRAT_FUZZ "Build the libFuzzer targets in tests/fuzz (Clang only)" OFF)

# compile_commands.json for clang-tidy (scripts/tidy).
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(fcl REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
# SLEEF (Debian's libsleef-dev) ships a pkg-config file, no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SLEEF REQUIRED IMPORTED_TARGET sleef)

# Warnings for sprat's own targets only.
add_library(sprat_warnings INTERFACE)
target_compile_options(sprat_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(SPRAT_WERROR)
  target_compile_options(sprat_warnings INTERFACE -Werror)
endif()

# Never fuse a*b + c into one rounding: the exact predicates' filters
# (lib/geometry/clipping.cpp) bound the rounding of each operation as written,
# and a contraction the compiler chooses would break them (GCC contracts by
# default wherever FMA exists: x86-64-v3, aarch64). std::fma stays fused.
# GCC 12's SLP vectoriser still fuses the two lanes of a rotation into
# vfmaddsub (the anchored spring's frames; Particles' world-frame update
# spells that fusion out with std::fma, rotate_fused in geometry/vec.hpp):
# harmless there, and the test clipping_has_no_packed_fma keeps it out of
# clipping.cpp.
add_compile_options(-ffp-contract=off)

# Instruction set. AVX2 + FMA (x86-64-v3, CPUs since 2013–2015): std::fma in
# the double-double code inline instead of a libm call, and wider vectors;
# one Table-1 cycle ≈ 7 % faster (README, Performance). "auto" uses it when
# the building machine runs it (sprat is built where it runs), else the
# baseline; "native", another -march value, or "" (the baseline) by hand.
set(SPRAT_MARCH "auto" CACHE STRING "-march for sprat and its tests: auto, native, x86-64-v3, ... or empty")
if(SPRAT_MARCH STREQUAL "auto")
  set(SPRAT_MARCH "")
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    include(CheckCXXSourceRuns)
    check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }"
                          SPRAT_HOST_RUNS_X86_64_V3)
    if(SPRAT_HOST_RUNS_X86_64_V3)
      set(SPRAT_MARCH "x86-64-v3")
    endif()
  endif()
endif()
if(SPRAT_MARCH)
  add_compile_options(-march=${SPRAT_MARCH})
  set(SPRAT_MARCH_SHOWN "${SPRAT_MARCH}")  # also in `sprat --version` (apps/build_info.hpp.in)
else()
  set(SPRAT_MARCH_SHOWN "baseline")
endif()
message(STATUS "sprat: -march=${SPRAT_MARCH_SHOWN}")

# Sanitizers apply to every target of this project (the libraries, the app,
# the tests), not to the prebuilt dependencies. -fno-sanitize-recover makes
# any UB report fatal, so a test cannot pass while UBSan complains;
# float-cast-overflow (a double outside an integer's range converted to it)
# is not part of GCC's "undefined" set.
if(SPRAT_SANITIZE)
  set(sprat_sanitize_flags -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                           -fno-omit-frame-pointer)
  add_compile_options(${sprat_sanitize_flags})
  add_link_options(${sprat_sanitize_flags})
endif()
# Fuzzing: coverage instrumentation for all sprat code; only the fuzz targets
# link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(SPRAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPRAT_FUZZ needs Clang (libFuzzer); configure with CXX=clang++ (see scripts/fuzz)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(lib)
add_subdirectory(contact_models)
add_subdirectory(apps)
if(SPRAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPRAT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SPRAT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
