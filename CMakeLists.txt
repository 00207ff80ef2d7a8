cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK (viz/) needs it for its MPI target.
project(netfall VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# No -ffast-math: results must be bit-identical and NaN checks must work. -O3 gives the same
# bits as -O2 (no reassociation, no FMA on the x86-64 baseline) and runs barriers A and B
# 3-4 % faster (docs/performance.md).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings on every target, as errors by default (CI builds with the default).
option(NETFALL_WERROR "Treat compiler warnings as errors" ON)
add_compile_options(-Wall -Wextra)
# At -O3, GCC 12 warns inside libstdc++'s std::string concatenation (-Wrestrict, a false
# positive many projects report), at code that only formats text.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options($<$<CONFIG:Release>:-Wno-restrict>)
endif()
if(NETFALL_WERROR)
  add_compile_options(-Werror)
endif()

# AddressSanitizer + UndefinedBehaviorSanitizer on every target (a debug-info build that
# stops at the first error); the unit tests run under it in CI.
option(NETFALL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(NETFALL_SANITIZE)
  # -Wmaybe-uninitialized gives false positives under the sanitizers' instrumentation (GCC 12
  # in libstdc++'s <regex>).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g
                      -Wno-maybe-uninitialized -UNDEBUG)  # and the asserts on
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

option(NETFALL_TESTS "Build the tests" ON)
option(NETFALL_BENCH "Build the benchmarks (tests/bench)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

# Program version and source revision, stamped into every run.h5.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE NETFALL_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE NETFALL_DIRTY ERROR_QUIET)
if(NOT NETFALL_REVISION)
  set(NETFALL_REVISION "unknown")
elseif(NETFALL_DIRTY)
  set(NETFALL_REVISION "${NETFALL_REVISION}-dirty")
endif()
configure_file(core/version.h.in ${CMAKE_BINARY_DIR}/generated/netfall/version.h @ONLY)

add_subdirectory(core)
# viz/ (VTK, offscreen) and reports/ (Qt, mustache) read only run folders.
if(EXISTS ${CMAKE_SOURCE_DIR}/viz/CMakeLists.txt)
  add_subdirectory(viz)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/reports/CMakeLists.txt)
  add_subdirectory(reports)
endif()
add_subdirectory(apps)

if(NETFALL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
