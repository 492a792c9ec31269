# Executables. `parasim`: offline runs and tools.
add_library(parasim_app_lib
  run_command.cc
  background_csv_writer.cc
  calibrate_command.cc
  campaign_command.cc
  progress.cc
  spectrum_command.cc
)
find_package(Threads REQUIRED)
target_link_libraries(parasim_app_lib PUBLIC parasim_sim Threads::Threads
                                      PRIVATE yaml-cpp spdlog::spdlog parasim_warnings)
target_link_libraries(parasim_app_lib PRIVATE parasim_analysis parasim_campaign parasim_campaign_run parasim_number_format)
target_compile_definitions(parasim_app_lib PRIVATE PARASIM_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_run.py")

add_executable(parasim parasim_main.cc)
target_link_libraries(parasim PRIVATE parasim_app_lib CLI11::CLI11 spdlog::spdlog parasim_warnings)
target_compile_definitions(parasim PRIVATE PARASIM_VERSION="${PROJECT_VERSION}")

# `parasim-server`: the long-running simulation server.
add_executable(parasim-server parasim_server_main.cc server_config.cc)
target_link_libraries(parasim-server PRIVATE parasim_server_transport parasim_transport
                      parasim_security_files yaml-cpp CLI11::CLI11 spdlog::spdlog parasim_warnings)
target_compile_definitions(parasim-server PRIVATE PARASIM_VERSION="${PROJECT_VERSION}"
  PARASIM_DEFAULT_SERVER_CONFIG="${PROJECT_SOURCE_DIR}/config/server.yaml")

install(TARGETS parasim parasim-server RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_run.py DESTINATION share/parasim)

# `parasim-replay`: a recorded session streamed again.
add_executable(parasim-replay parasim_replay_main.cc)
target_link_libraries(parasim-replay PRIVATE parasim_server_transport parasim_transport
                      CLI11::CLI11 spdlog::spdlog parasim_warnings)
install(TARGETS parasim-replay RUNTIME DESTINATION bin)
