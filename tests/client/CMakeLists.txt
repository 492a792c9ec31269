# parasim_client: key-expression handling, conversions and the tools' output formats without
# traffic, then the library against a fake server process over loopback.
parasim_add_test(client_unit_test SOURCES client_unit_test.cc
                 LIBS parasim_client parasim_client_tools parasim_transport)
# The unit test also reaches the library's internal headers (client/idl_conversions.h...).
target_include_directories(client_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/client_examples)

# The fake server: canned replies to LIST/GET/CREATE, State/SessionInfo/Event for its sessions.
add_executable(parasim_fake_server fake_server.cc)
target_link_libraries(parasim_fake_server PRIVATE parasim_transport parasim_warnings)

foreach(test client_loopback_test client_liveliness_test)
  parasim_add_test(${test} SOURCES ${test}.cc LIBS parasim_client)
  target_compile_definitions(${test} PRIVATE PARASIM_FAKE_SERVER="$<TARGET_FILE:parasim_fake_server>")
  add_dependencies(${test} parasim_fake_server)
endforeach()

# The programs as a user runs them, against the fake server.
parasim_add_test(client_tools_test SOURCES client_tools_test.cc LIBS parasim_client)
target_compile_definitions(client_tools_test PRIVATE
  PARASIM_FAKE_SERVER="$<TARGET_FILE:parasim_fake_server>"
  PARASIM_CTL="$<TARGET_FILE:parasim-ctl>"
  PARASIM_MONITOR="$<TARGET_FILE:parasim-monitor>"
  PARASIM_LOCKSTEP="$<TARGET_FILE:parasim-lockstep>"
  PARASIM_FLIGHT_COMPUTER="$<TARGET_FILE:flight_computer>")
add_dependencies(client_tools_test parasim_fake_server parasim-ctl parasim-monitor
                 parasim-lockstep flight_computer)

# The library against the real parasim-server (a separate process): pull handlers, the shared
# dispatch thread, CallAsync, the default timeout, the typed setters.
parasim_add_test(client_server_test SOURCES client_server_test.cc LIBS parasim_client)
target_compile_definitions(client_server_test PRIVATE PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>")
add_dependencies(client_server_test parasim-server)

# parasim-gateway without a network: the dictionary from the IDL and the missions, the Hub,
# the recordings read back.
parasim_add_test(gateway_test SOURCES gateway_test.cc LIBS parasim_gateway_lib)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(gateway_test PRIVATE nlohmann_json::nlohmann_json)
# The program's flags too (not in the ThreadSanitizer build: Boost.Asio's fences do not compile
# under -fsanitize=thread with -Werror).
target_compile_definitions(gateway_test PRIVATE PARASIM_GATEWAY="$<TARGET_FILE:parasim-gateway>")
add_dependencies(gateway_test parasim-gateway)

# parasim-gateway with the real server under bad input (node and the `ws` package of
# client_examples/openmct, installed by scripts/setup-debian.sh; skipped, exit 77, without them).
find_program(PARASIM_NODE node)
if(PARASIM_NODE)
  add_test(NAME gateway_bad_input_test
           COMMAND ${PARASIM_NODE} --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/gateway_bad_input_test.js)
  set_tests_properties(gateway_bad_input_test PROPERTIES
    TIMEOUT 300 SKIP_RETURN_CODE 77
    ENVIRONMENT "PARASIM_SERVER=$<TARGET_FILE:parasim-server>;PARASIM_GATEWAY=$<TARGET_FILE:parasim-gateway>;NODE_PATH=${PROJECT_SOURCE_DIR}/client_examples/openmct/node_modules")
endif()

# The Open MCT app in Debian's headless Chromium (puppeteer-core), against the real server and
# gateway; skipped (exit 77) only without Chromium. Screenshots in openmct_screenshots/.
if(PARASIM_NODE)
  add_test(NAME openmct_browser_test
           COMMAND ${PARASIM_NODE} --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/openmct_browser_test.js)
  set_tests_properties(openmct_browser_test PROPERTIES
    TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
    ENVIRONMENT "PARASIM_SERVER=$<TARGET_FILE:parasim-server>;PARASIM_GATEWAY=$<TARGET_FILE:parasim-gateway>;PARASIM_CTL=$<TARGET_FILE:parasim-ctl>;PARASIM_SCREENSHOT_DIR=${CMAKE_CURRENT_BINARY_DIR}/openmct_screenshots;NODE_PATH=${PROJECT_SOURCE_DIR}/client_examples/openmct/node_modules")
endif()
