# Offline analysis of results: spectra and the index of similarity (no physics, no solver).
add_library(parasim_analysis
  spectrum.cc
)
target_link_libraries(parasim_analysis PUBLIC parasim_common Eigen3::Eigen PRIVATE parasim_text_file parasim_warnings)
