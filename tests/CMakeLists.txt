# Tests mirror server/: tests/physics/atmosphere_test.cc tests server/physics/atmosphere.cc.
# Data files the tests read live in tests/data; PARASIM_SOURCE_DIR points at the repository.
function(parasim_add_test name)
  # PROPERTIES: more test properties of every discovered case (e.g. FIXTURES_REQUIRED x).
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main parasim_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             PARASIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${ARG_PROPERTIES})
endfunction()

add_subdirectory(common)
add_subdirectory(physics)
add_subdirectory(analysis)
add_subdirectory(mission)
add_subdirectory(solver)
add_subdirectory(sim)
add_subdirectory(campaign)
add_subdirectory(app)
add_subdirectory(session)
add_subdirectory(transport)
add_subdirectory(client)
add_subdirectory(integration)
add_subdirectory(interop)
add_subdirectory(validation)
add_subdirectory(test_utilities)
add_subdirectory(scripts)
