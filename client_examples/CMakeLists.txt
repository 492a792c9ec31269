# The client side of parasim: a library that hides DDS behind plain C++ types, and the example
# programs built on it. Only the library's .cc files that talk to DDS include Fast DDS headers;
# the programs include "parasim/client/parasim_client.h" alone.
add_library(parasim_client
  client/idl_conversions.cc
  client/names.cc
  client/parasim_client.cc
  client/subscription_plan.cc
)
# The public header has an include root of its own (client/include): users see
# "parasim/client/..." and nothing else of the library; its internal headers ("client/...")
# are private to it.
target_include_directories(parasim_client
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/client/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(parasim_client
  PUBLIC parasim_common parasim_security_files
  PRIVATE parasim_transport parasim_warnings)

# Output helpers and the connection flags shared by the programs (no DDS).
add_library(parasim_client_tools STATIC tools/connection.cc tools/format.cc)
target_include_directories(parasim_client_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(parasim_client_tools PUBLIC parasim_client CLI11::CLI11 PRIVATE parasim_warnings)

add_executable(parasim-ctl parasim_ctl.cc)
target_link_libraries(parasim-ctl PRIVATE parasim_client_tools CLI11::CLI11 parasim_warnings)

add_executable(parasim-monitor parasim_monitor.cc)
target_link_libraries(parasim-monitor PRIVATE parasim_client_tools CLI11::CLI11 parasim_warnings)

add_executable(parasim-lockstep parasim_lockstep.cc)
target_link_libraries(parasim-lockstep PRIVATE parasim_client_tools CLI11::CLI11 parasim_warnings)

# Hardware in the loop (docs/hil.md): a deployment computer on the sensor streams and pyro channels.
add_executable(flight_computer flight_computer.cc)
target_link_libraries(flight_computer PRIVATE parasim_client_tools CLI11::CLI11 parasim_warnings)

install(TARGETS parasim-ctl parasim-monitor parasim-lockstep RUNTIME DESTINATION bin)

# parasim-gateway (docs/gateway.md): the client library's streams for browsers, over WebSocket
# and HTTP with Boost.Beast (Debian's libboost-dev, header-only, on Boost.Asio), JSON with
# nlohmann-json3-dev. The dictionary is generated from idl/parasim.idl, whose text is compiled
# into the program (and the missions read at start).
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
set(parasim_idl_file ${PROJECT_SOURCE_DIR}/idl/parasim.idl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${parasim_idl_file})
file(READ ${parasim_idl_file} parasim_idl_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gateway_idl_text.cc.tmp
  "// Generated from idl/parasim.idl by client_examples/CMakeLists.txt: do not edit.\n"
  "#include \"gateway/dictionary.h\"\n"
  "namespace parasim::gateway {\n"
  "std::string_view EmbeddedIdl() {\n"
  "  static const char kText[] = R\"parasimidl(${parasim_idl_text})parasimidl\";\n"
  "  return std::string_view(kText, sizeof(kText) - 1);\n"
  "}\n"
  "}  // namespace parasim::gateway\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/gateway_idl_text.cc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/gateway_idl_text.cc COPYONLY)

# The parts without a network: dictionary, hub, recordings (unit-tested in tests/client).
add_library(parasim_gateway_lib STATIC
  gateway/dictionary.cc
  gateway/hub.cc
  gateway/recordings.cc
  ${CMAKE_CURRENT_BINARY_DIR}/gateway_idl_text.cc
)
target_include_directories(parasim_gateway_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(parasim_gateway_lib
  PUBLIC parasim_client parasim_key_expr parasim_identifier
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json parasim_warnings)

add_executable(parasim-gateway gateway/parasim_gateway.cc gateway/gateway_server.cc)
target_compile_definitions(parasim-gateway PRIVATE
  PARASIM_DEFAULT_MISSIONS_DIR="${PROJECT_SOURCE_DIR}/config/missions"
  BOOST_BEAST_USE_STD_STRING_VIEW)
target_link_libraries(parasim-gateway PRIVATE parasim_gateway_lib parasim_client_tools
  Boost::boost nlohmann_json::nlohmann_json Threads::Threads CLI11::CLI11 parasim_warnings)
install(TARGETS parasim-gateway RUNTIME DESTINATION bin)
