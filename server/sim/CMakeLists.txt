# One simulation: model + integrator + timeline, stepping and outputs. No threads, no DDS.
add_library(parasim_sim
  sm1_setup.cc
  sm2_setup.cc
  descent_model.cc
  trim.cc
  checkpoint.cc
  simulation.cc
  results.cc
)
target_link_libraries(parasim_sim PUBLIC parasim_mission parasim_solver parasim_physics parasim_sensors
                                  PRIVATE parasim_number_format spdlog::spdlog parasim_warnings)
