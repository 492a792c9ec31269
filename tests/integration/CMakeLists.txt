# Integration: the real server and real clients as separate processes over DDS on loopback.
parasim_add_test(server_integration_test SOURCES server_integration_test.cc
  LIBS parasim_client parasim_session)
target_compile_definitions(server_integration_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_REPLAY_EXE="$<TARGET_FILE:parasim-replay>"
  PARASIM_CTL_EXE="$<TARGET_FILE:parasim-ctl>")
add_dependencies(server_integration_test parasim-server parasim-replay parasim-ctl)

# A flooding peer for server_resources_test: raw DDS, no client library.
add_executable(command_flood command_flood.cc)
target_link_libraries(command_flood PRIVATE parasim_transport parasim_warnings)
# A peer whose reply reader comes after its command was answered.
add_executable(late_reply_reader late_reply_reader.cc)
target_link_libraries(late_reply_reader PRIVATE parasim_transport parasim_warnings)
parasim_add_test(server_resources_test SOURCES server_resources_test.cc LIBS parasim_client)
target_compile_definitions(server_resources_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_FLOOD_EXE="$<TARGET_FILE:command_flood>"
  PARASIM_LATE_READER_EXE="$<TARGET_FILE:late_reply_reader>")
add_dependencies(server_resources_test parasim-server command_flood late_reply_reader)

# DDS Security: the demo setup of scripts/make-security-demo.sh, made once per build directory by
# the SecurityDemoSetup test (a fixture of the others), and a secured server with clients of each
# identity.
set(PARASIM_SECURITY_DEMO_DIR ${CMAKE_CURRENT_BINARY_DIR}/security-demo)
add_test(NAME SecurityDemoSetup
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-security-demo.sh ${PARASIM_SECURITY_DEMO_DIR})
set_tests_properties(SecurityDemoSetup PROPERTIES FIXTURES_SETUP security_demo TIMEOUT 60)
add_executable(security_integration_test security_test.cc)
target_link_libraries(security_integration_test PRIVATE parasim_client GTest::gtest_main parasim_warnings)
target_include_directories(security_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(security_integration_test PRIVATE
  PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_MONITOR_EXE="$<TARGET_FILE:parasim-monitor>"
  PARASIM_SECURITY_DEMO_DIR="${PARASIM_SECURITY_DEMO_DIR}")
add_dependencies(security_integration_test parasim-server parasim-monitor)
gtest_discover_tests(security_integration_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED security_demo)

# CHECKPOINT, RESTORE and the sessions a killed server offers back, with real processes.
parasim_add_test(checkpoint_restore_test SOURCES checkpoint_restore_test.cc
  LIBS parasim_client parasim_session)
target_compile_definitions(checkpoint_restore_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>")
add_dependencies(checkpoint_restore_test parasim-server)

# Faults that must not take the server down: a reader that never reads, a client killed mid
# request, a full disk (tmpfs in a private mount namespace), a link cut between network
# namespaces. The last two skip without root.
parasim_add_test(server_faults_test SOURCES server_faults_test.cc LIBS parasim_client)
target_compile_definitions(server_faults_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_CTL_EXE="$<TARGET_FILE:parasim-ctl>"
  PARASIM_FLOOD_EXE="$<TARGET_FILE:command_flood>")
add_dependencies(server_faults_test parasim-server parasim-ctl command_flood)

# Hardware in the loop: the example flight computer flies the ARD-HIL mission against a real
# server from its sensor streams and pyro channels (docs/hil.md).
parasim_add_test(hil_test SOURCES hil_test.cc LIBS parasim_client)
target_compile_definitions(hil_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_FLIGHT_COMPUTER_EXE="$<TARGET_FILE:flight_computer>")
add_dependencies(hil_test parasim-server flight_computer)

# A Monte Carlo campaign inside the server, made and watched by parasim-ctl processes and
# checked against `parasim campaign` (docs/campaign.md, "In the server").
parasim_add_test(campaign_server_test SOURCES campaign_session_test.cc)
target_compile_definitions(campaign_server_test PRIVATE
  PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
  PARASIM_CTL_EXE="$<TARGET_FILE:parasim-ctl>"
  PARASIM_EXE="$<TARGET_FILE:parasim>")
add_dependencies(campaign_server_test parasim-server parasim-ctl parasim)
