add_library(parasim_common INTERFACE)
target_include_directories(parasim_common INTERFACE ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(parasim_common INTERFACE Eigen3::Eigen)
