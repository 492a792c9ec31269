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

# Output helpers shared by the programs (no DDS).
add_library(parasim_client_tools STATIC tools/format.cc)
target_include_directories(parasim_client_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(parasim_client_tools PUBLIC parasim_client PRIVATE parasim_warnings)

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
