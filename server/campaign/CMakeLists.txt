# Monte Carlo dispersion campaigns: the campaign file, the sampling of each run's inputs, their
# application to the mission, and the summary statistics (no simulation: app/ runs them).
add_library(parasim_campaign
  campaign.cc
  hdf5_table.cc
  random.cc
  statistics.cc
)
target_link_libraries(parasim_campaign PUBLIC parasim_common parasim_physics yaml-cpp
                      PRIVATE parasim_mission
                      PRIVATE parasim_text_file HDF5::HDF5 parasim_warnings)
