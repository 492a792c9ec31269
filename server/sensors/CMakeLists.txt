# Sensor models for hardware in the loop: pure functions of the simulation's truth.
add_library(parasim_sensors
  sensors.cc
)
target_link_libraries(parasim_sensors PUBLIC parasim_physics PRIVATE parasim_warnings)
