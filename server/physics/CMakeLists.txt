# Pure physics: functions of (time, state, parameters). No I/O, no solver handles.
add_library(parasim_physics
  atmosphere.cc
  aero_table.cc
  aero_table_2d.cc
  canopy_aero.cc
  wind.cc
  earth.cc
  quaternion.cc
  parachute.cc
  riser.cc
  sm1.cc
  sm2.cc
  dryden.cc
  gust_field.cc
  added_mass.cc
  suspension_torsion.cc
)
target_link_libraries(parasim_physics PUBLIC parasim_common PRIVATE parasim_warnings)
