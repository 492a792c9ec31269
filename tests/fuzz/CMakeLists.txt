# libFuzzer harnesses (docs/fuzzing.md); built only with -DPARASIM_FUZZ=ON (the top-level
# CMakeLists.txt compiles all project code for them). Each harness is smoke-tested by ctest: a
# fixed number of runs over its seed corpus (corpus/<harness>/), new inputs going to a scratch
# folder in the build tree, never into the repository. scripts/fuzz.sh runs them for longer.
set(PARASIM_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# parasim_add_fuzzer(name RUNS n SOURCES ... LIBS ...): the harness `name` and its smoke test
# FuzzSmoke.<name>: n runs from its seed corpus (smoke.cmake), with the dictionary <name minus
# _fuzzer>.dict if there is one.
function(parasim_add_fuzzer name)
  cmake_parse_arguments(ARG "" "RUNS" "SOURCES;LIBS" ${ARGN})
  string(REGEX REPLACE "_fuzzer$" "" short ${name})
  set(dict ${CMAKE_CURRENT_SOURCE_DIR}/${short}.dict)
  if(NOT EXISTS ${dict})
    set(dict "")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} parasim_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME FuzzSmoke.${name}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}>
                   -DCORPUS=${PARASIM_FUZZ_CORPUS}/${name}
                   -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/smoke/${name} -DRUNS=${ARG_RUNS} -DDICT=${dict}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cmake)
  set_tests_properties(FuzzSmoke.${name} PROPERTIES TIMEOUT 180)
endfunction()

parasim_add_fuzzer(mission_loader_fuzzer RUNS 8000
  SOURCES mission_loader_fuzzer.cc LIBS parasim_mission)
parasim_add_fuzzer(table_io_fuzzer RUNS 50000
  SOURCES table_io_fuzzer.cc LIBS parasim_mission)
parasim_add_fuzzer(server_config_fuzzer RUNS 20000
  SOURCES server_config_fuzzer.cc ${PROJECT_SOURCE_DIR}/server/app/server_config.cc
  LIBS parasim_session parasim_security_files yaml-cpp)
# The IDL conversion compiled in, not parasim_server_transport: the command service and the
# participant code, which the harness does not use, stay out of the build.
parasim_add_fuzzer(command_fuzzer RUNS 1000
  SOURCES command_fuzzer.cc ${PROJECT_SOURCE_DIR}/server/transport/conversion.cc
  LIBS parasim_session parasim_idl fastrtps spdlog::spdlog)

# The command seeds are made by a program (serialized samples, not text): FuzzSeeds.command_fuzzer
# fails when the committed ones are not what it makes (the IDL changed: write them again with
# `command_fuzzer_seeds write tests/fuzz/corpus/command_fuzzer`).
add_executable(command_fuzzer_seeds command_seeds.cc)
target_link_libraries(command_fuzzer_seeds PRIVATE parasim_idl parasim_warnings)
target_compile_definitions(command_fuzzer_seeds PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME FuzzSeeds.command_fuzzer
         COMMAND command_fuzzer_seeds check ${PARASIM_FUZZ_CORPUS}/command_fuzzer)

# All harnesses and the seed generator: `cmake --build DIR --target parasim_fuzzers`.
add_custom_target(parasim_fuzzers DEPENDS mission_loader_fuzzer table_io_fuzzer
                  server_config_fuzzer command_fuzzer command_fuzzer_seeds)
