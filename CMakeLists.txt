cmake_minimum_required(VERSION 3.25)
project(parasim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PARASIM_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(PARASIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PARASIM_BUILD_BENCH "Build the Google Benchmark programs" ON)

# A sanitizer build (CI runs the concurrent parts of the suite under ThreadSanitizer:
# scripts/test.sh). Applies to all project code; the Debian libraries are not instrumented.
set(PARASIM_SANITIZE "" CACHE STRING "Build with -fsanitize=<value> (e.g. thread, address); empty: none")
if(PARASIM_SANITIZE)
  add_compile_options(-fsanitize=${PARASIM_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${PARASIM_SANITIZE})
endif()
# libFuzzer harnesses (tests/fuzz, docs/fuzzing.md), in a build directory of their own: all
# project code is compiled with coverage instrumentation, AddressSanitizer and
# UndefinedBehaviorSanitizer (any UB report aborts, so that the fuzzer keeps the input), and
# with assertions on (a broken invariant is a finding too); only the harnesses link libFuzzer.
option(PARASIM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang only)" OFF)
if(PARASIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PARASIM_FUZZ needs clang's libFuzzer, but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). Configure a build "
                        "directory of its own with -DCMAKE_CXX_COMPILER=clang++-14 (Debian 12: the "
                        "packages clang-14 and libclang-rt-14-dev), e.g. scripts/fuzz.sh does.")
  endif()
  if(PARASIM_SANITIZE)
    message(FATAL_ERROR "PARASIM_FUZZ brings its own sanitizers (address, undefined); leave "
                        "PARASIM_SANITIZE empty")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()

if(PARASIM_SANITIZE STREQUAL "thread")
  # Fast DDS' timed mutex locks made visible to the sanitizer (see the file); in every program.
  add_library(parasim_tsan_clocklock OBJECT cmake/tsan_clocklock.cc)
  link_libraries(parasim_tsan_clocklock)
endif()

# Link-time optimisation of the optimised (Release) builds: every residual evaluation calls small
# functions of other files (quaternion, riser, aerodynamic tables, atmosphere), which only the
# link can inline. It changes no result: no option that reorders floating-point arithmetic is on.
include(CheckIPOSupported)
check_ipo_supported(RESULT parasim_ipo_supported LANGUAGES CXX)
option(PARASIM_LTO "Link-time optimisation in Release builds" ${parasim_ipo_supported})
if(PARASIM_LTO)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)
endif()

# Warnings for project code only (generated and third-party code is not ours to fix).
add_library(parasim_warnings INTERFACE)
target_compile_options(parasim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                  $<$<BOOL:${PARASIM_WERROR}>:-Werror>)

# SUNDIALS. Debian 12's libsundials-dev is compiled without optimisation; scripts/build-sundials.sh
# builds the same release from Debian's source package with optimisation into a project-local
# prefix (which scripts/test.sh, scripts/reference-run.sh and scripts/run-benchmarks.sh run first).
#   auto     the project-local build if it is complete (its stamp file exists), else the system's
#            (with a warning: on Debian 12 that one is unoptimised)
#   bundled  the project-local build; configuring fails if it is missing
#   system   the system's (find_package's own search, or SUNDIALS_DIR): for distributions whose
#            SUNDIALS >= 6.4 is optimised
set(PARASIM_SUNDIALS auto CACHE STRING "Which SUNDIALS to build against: auto, bundled or system")
set_property(CACHE PARASIM_SUNDIALS PROPERTY STRINGS auto bundled system)
set(PARASIM_SUNDIALS_PREFIX "${CMAKE_CURRENT_SOURCE_DIR}/.deps/sundials-6.4.1" CACHE PATH
    "Prefix of the project-local SUNDIALS (scripts/build-sundials.sh PREFIX)")
set(parasim_sundials_components ida kinsol nvecserial sunmatrixdense sunlinsoldense)
set(parasim_sundials_stamp "${PARASIM_SUNDIALS_PREFIX}/parasim-build.stamp")
if(NOT PARASIM_SUNDIALS MATCHES "^(auto|bundled|system)$")
  message(FATAL_ERROR "PARASIM_SUNDIALS must be auto, bundled or system, not '${PARASIM_SUNDIALS}'")
endif()
if(PARASIM_SUNDIALS STREQUAL "bundled" OR
   (PARASIM_SUNDIALS STREQUAL "auto" AND EXISTS "${parasim_sundials_stamp}"))
  set(parasim_sundials_choice "bundled:${PARASIM_SUNDIALS_PREFIX}")
else()
  set(parasim_sundials_choice system)
endif()
# find_package keeps the folder it found in SUNDIALS_DIR: forget it when the choice changes (e.g.
# the project-local build appeared after a first configuration against the system's).
if(DEFINED PARASIM_SUNDIALS_CHOSEN AND NOT PARASIM_SUNDIALS_CHOSEN STREQUAL parasim_sundials_choice)
  unset(SUNDIALS_DIR CACHE)
endif()
set(PARASIM_SUNDIALS_CHOSEN "${parasim_sundials_choice}" CACHE INTERNAL "")
if(parasim_sundials_choice STREQUAL "system")
  find_package(SUNDIALS 6.4 COMPONENTS ${parasim_sundials_components})
  if(NOT SUNDIALS_FOUND)
    message(FATAL_ERROR "No SUNDIALS >= 6.4 with ${parasim_sundials_components} found: run "
                        "scripts/build-sundials.sh (the project-local build, found automatically), "
                        "or set SUNDIALS_DIR to the folder of an installed SUNDIALSConfig.cmake")
  endif()
  message(STATUS "SUNDIALS ${SUNDIALS_VERSION}: the system's (${SUNDIALS_DIR})")
  if(PARASIM_SUNDIALS STREQUAL "auto")
    message(WARNING "Building against the system's SUNDIALS (${SUNDIALS_DIR}). Debian 12's is "
                    "compiled without optimisation: run scripts/build-sundials.sh for an optimised "
                    "build of the same release (found automatically), or configure with "
                    "-DPARASIM_SUNDIALS=system to say that this one is meant.")
  endif()
else()
  if(NOT EXISTS "${parasim_sundials_stamp}")
    message(FATAL_ERROR "No complete SUNDIALS build in ${PARASIM_SUNDIALS_PREFIX}: run "
                        "scripts/build-sundials.sh ${PARASIM_SUNDIALS_PREFIX}")
  endif()
  # A SUNDIALS_DIR left in the cache from elsewhere (a build folder first configured before the
  # choice existed) would win over PATHS even with NO_DEFAULT_PATH: forget it unless it is the
  # prefix's, and check what was found.
  if(SUNDIALS_DIR AND NOT SUNDIALS_DIR MATCHES "^${PARASIM_SUNDIALS_PREFIX}/")
    unset(SUNDIALS_DIR CACHE)
  endif()
  find_package(SUNDIALS 6.4.1 EXACT REQUIRED COMPONENTS ${parasim_sundials_components}
               PATHS "${PARASIM_SUNDIALS_PREFIX}" NO_DEFAULT_PATH)
  if(NOT SUNDIALS_DIR MATCHES "^${PARASIM_SUNDIALS_PREFIX}/")
    message(FATAL_ERROR "SUNDIALS was found in ${SUNDIALS_DIR}, not in the project-local build "
                        "${PARASIM_SUNDIALS_PREFIX}; remove SUNDIALS_DIR from the cache")
  endif()
  # Any change of the project-local build (rebuilt with other flags) configures again.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${parasim_sundials_stamp}")
  message(STATUS "SUNDIALS ${SUNDIALS_VERSION}: the project-local build (${PARASIM_SUNDIALS_PREFIX})")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
# Dragonbox (header-only): the shortest round-trip digits of a double, for the time histories.
find_package(dragonbox REQUIRED)
find_package(CLI11 REQUIRED)
# HDF5 (C library): the campaigns' columnar output (server/campaign/hdf5_table.h says why).
# FindHDF5 compiles a C probe: enable C (SUNDIALS' build already needs a C compiler).
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)  # targets fastrtps, fastcdr (no namespace)
find_program(FASTDDSGEN fastddsgen REQUIRED)

enable_testing()

add_subdirectory(idl)
add_subdirectory(server)
add_subdirectory(client_examples)
if(PARASIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(PARASIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(PARASIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
  if(PARASIM_BUILD_TESTS)
    add_subdirectory(tests/bench)
  endif()
endif()

# The configuration (server settings, QoS profiles, missions and their tables) next to the
# executables: <prefix>/share/parasim/config.
install(DIRECTORY config/ DESTINATION share/parasim/config)
