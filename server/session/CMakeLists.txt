# Sessions: state machine, clock modes, recording, the manager. No DDS.
add_library(parasim_session
  session.cc
  recorder.cc
  session_manager.cc
  cpu_partition.cc
  campaign_session.cc
)
target_link_libraries(parasim_session PUBLIC parasim_sim parasim_key_expr parasim_identifier parasim_campaign_run PRIVATE spdlog::spdlog yaml-cpp parasim_number_format parasim_warnings)
find_package(Threads REQUIRED)
target_link_libraries(parasim_session PUBLIC Threads::Threads)
