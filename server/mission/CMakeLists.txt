# Mission files: YAML and CSV tables in, validated immutable Mission out.
add_library(parasim_mission
  table_io.cc
  mission_loader.cc
  mission_parameters.cc
)
target_link_libraries(parasim_mission PUBLIC parasim_physics parasim_sensors parasim_text_file PRIVATE yaml-cpp parasim_identifier parasim_warnings)
