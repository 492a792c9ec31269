parasim_add_test(ard_reference_test SOURCES ard_reference_test.cc LIBS parasim_app_lib parasim_mission)
parasim_add_test(calibrate_command_test SOURCES calibrate_command_test.cc LIBS parasim_app_lib parasim_mission)
parasim_add_test(parasim_cli_test SOURCES parasim_cli_test.cc LIBS parasim_sim)
target_compile_definitions(parasim_cli_test PRIVATE PARASIM_EXE="$<TARGET_FILE:parasim>")
add_dependencies(parasim_cli_test parasim)
parasim_add_test(spectrum_cli_test SOURCES spectrum_cli_test.cc)
target_compile_definitions(spectrum_cli_test PRIVATE PARASIM_EXE="$<TARGET_FILE:parasim>")
add_dependencies(spectrum_cli_test parasim)
parasim_add_test(stall_watch_test SOURCES stall_watch_test.cc LIBS parasim_common)
parasim_add_test(ard_sm2_reference_test SOURCES ard_sm2_reference_test.cc LIBS parasim_app_lib parasim_mission)
parasim_add_test(server_config_test
  SOURCES server_config_test.cc ${PROJECT_SOURCE_DIR}/server/app/server_config.cc
  LIBS parasim_session yaml-cpp)
parasim_add_test(background_csv_writer_test SOURCES background_csv_writer_test.cc LIBS parasim_app_lib)
