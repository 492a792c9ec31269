parasim_add_test(qos_test SOURCES qos_test.cc LIBS parasim_transport)
parasim_add_test(participant_test SOURCES participant_test.cc LIBS parasim_transport)
parasim_add_test(topics_test SOURCES topics_test.cc LIBS parasim_transport)
parasim_add_test(reply_filter_test SOURCES reply_filter_test.cc LIBS parasim_transport)
parasim_add_test(key_expr_filter_test SOURCES key_expr_filter_test.cc LIBS parasim_transport)
parasim_add_test(conversion_test SOURCES conversion_test.cc
                 LIBS parasim_server_transport parasim_transport)
parasim_add_test(server_bridge_test SOURCES server_bridge_test.cc
                 LIBS parasim_server_transport parasim_transport)

# Two processes over loopback: the helper writes, the test reads (it starts the helper itself).
add_executable(dds_loopback_helper dds_loopback_helper.cc state_fixture.cc)
target_link_libraries(dds_loopback_helper PRIVATE parasim_transport parasim_warnings)
parasim_add_test(dds_loopback_test SOURCES dds_loopback_test.cc state_fixture.cc
                 LIBS parasim_transport)
target_compile_definitions(dds_loopback_test
  PRIVATE PARASIM_LOOPBACK_HELPER="$<TARGET_FILE:dds_loopback_helper>")
add_dependencies(dds_loopback_test dds_loopback_helper)
parasim_add_test(type_support_test SOURCES type_support_test.cc LIBS parasim_transport)

# DDS Security: the properties, and subjects checked against the GUIDs Fast DDS derives from the
# demo certificates (the SecurityDemoSetup fixture of tests/integration makes them).
parasim_add_test(transport_security_test SOURCES security_test.cc LIBS parasim_transport
                 PROPERTIES FIXTURES_REQUIRED security_demo)
target_compile_definitions(transport_security_test PRIVATE
  PARASIM_SECURITY_DEMO_DIR="${PROJECT_BINARY_DIR}/tests/integration/security-demo")
