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

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS ida kinsol nvecserial sunmatrixdense sunlinsoldense)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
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
if(PARASIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The configuration (server settings, QoS profiles, missions and their tables) next to the
# executables: <prefix>/share/parasim/config.
install(DIRECTORY config/ DESTINATION share/parasim/config)
