# Monte Carlo dispersion campaigns: the campaign file, the sampling of each run's inputs, their
# application to the mission, and the summary statistics (no simulation: parasim_campaign_run).
add_library(parasim_campaign
  campaign.cc
  hdf5_table.cc
  random.cc
  statistics.cc
)
target_link_libraries(parasim_campaign PUBLIC parasim_common parasim_physics parasim_mission
                                             yaml-cpp
                      PRIVATE parasim_text_file HDF5::HDF5 parasim_warnings)

# One run of a campaign and the rows of runs.csv: shared by `parasim campaign` and the server's
# campaign sessions, so that both give the same row for the same run.
add_library(parasim_campaign_run campaign_run.cc)
target_link_libraries(parasim_campaign_run PUBLIC parasim_campaign parasim_sim
                      PRIVATE parasim_number_format parasim_text_file parasim_warnings)
