# Google Benchmark programs (the root adds this folder when PARASIM_BUILD_BENCH is ON and has
# found `benchmark`). Run them from any folder; scripts/run-benchmarks.sh builds them in Release
# and runs them. What the figures mean: bench/README.md.

# What the SM1 and SM2 benchmarks share: the whole ARD mission, the summary, memory.
add_library(parasim_engine_bench STATIC engine_bench.cc)
target_link_libraries(parasim_engine_bench PUBLIC parasim_sim parasim_mission benchmark::benchmark
                                           PRIVATE parasim_warnings)
# The mission files are read from the source tree, wherever the program runs from.
target_compile_definitions(parasim_engine_bench PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# SM1: one residual evaluation, the whole ARD mission, memory.
add_executable(parasim_sm1_bench sm1_bench.cc)
target_link_libraries(parasim_sm1_bench PRIVATE parasim_engine_bench parasim_warnings)

# SM2: the same figures as SM1's.
add_executable(parasim_sm2_bench sm2_bench.cc)
target_link_libraries(parasim_sm2_bench PRIVATE parasim_engine_bench parasim_warnings)

# The time history's cost: the ARD mission with and without `--out`'s writer, interleaved.
add_executable(parasim_output_bench output_bench.cc)
target_link_libraries(parasim_output_bench PRIVATE parasim_app_lib parasim_mission parasim_warnings)
target_compile_definitions(parasim_output_bench PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Server: real-time sessions streaming at 50 Hz over the real DDS writers.
add_executable(parasim_server_scaling_bench server_scaling_bench.cc)
target_link_libraries(parasim_server_scaling_bench PRIVATE parasim_server_transport
                      parasim_transport parasim_client parasim_warnings)
target_compile_definitions(parasim_server_scaling_bench PRIVATE
                           PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The engine's cost of each real-time tick along the mission (what a burst of sessions meets).
add_executable(parasim_tick_cost_bench tick_cost_bench.cc)
target_link_libraries(parasim_tick_cost_bench PRIVATE parasim_session parasim_warnings)
target_compile_definitions(parasim_tick_cost_bench PRIVATE
                           PARASIM_MISSIONS_DIR="${PROJECT_SOURCE_DIR}/config/missions")

# Lockstep STEP round trip against a bare Fast DDS ping-pong of the same sample sizes.
if(TARGET parasim_client)
  add_executable(parasim_lockstep_bench lockstep_bench.cc)
  target_link_libraries(parasim_lockstep_bench PRIVATE parasim_client parasim_transport
                        parasim_session parasim_warnings)
  target_compile_definitions(parasim_lockstep_bench PRIVATE
                             PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
                             PARASIM_MISSIONS_DIR="${PROJECT_SOURCE_DIR}/config/missions")
  add_dependencies(parasim_lockstep_bench parasim-server)

  # Fan-out: one session at 1 kHz to 8 subscriber processes, reliable, counting lost samples.
  add_executable(parasim_fanout_bench fanout_bench.cc)
  target_link_libraries(parasim_fanout_bench PRIVATE parasim_client parasim_warnings)
  target_compile_definitions(parasim_fanout_bench PRIVATE
                             PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>")
  add_dependencies(parasim_fanout_bench parasim-server)

  # Hardware in the loop: STEP 1 ms, the IMU's sample, a command, against a real server.
  add_executable(parasim_hil_loop_bench hil_loop_bench.cc)
  target_link_libraries(parasim_hil_loop_bench PRIVATE parasim_client parasim_warnings)
  target_compile_definitions(parasim_hil_loop_bench PRIVATE
                             PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
                             PARASIM_MISSIONS_DIR="${PROJECT_SOURCE_DIR}/config/missions")
  add_dependencies(parasim_hil_loop_bench parasim-server)
endif()

# One `parasim-ctl list` against an idle server, as a user runs it (process start to exit);
# --loss preloads the datagram-dropping shim into both.
if(TARGET parasim-ctl)
  add_library(parasim_datagram_loss_shim MODULE datagram_loss_shim.cc)
  target_link_libraries(parasim_datagram_loss_shim PRIVATE parasim_warnings ${CMAKE_DL_LIBS})
  add_executable(parasim_ctl_latency_bench ctl_latency_bench.cc)
  target_link_libraries(parasim_ctl_latency_bench PRIVATE parasim_warnings)
  target_compile_definitions(parasim_ctl_latency_bench PRIVATE
                             PARASIM_SERVER_EXE="$<TARGET_FILE:parasim-server>"
                             PARASIM_CTL_EXE="$<TARGET_FILE:parasim-ctl>"
                             PARASIM_DATAGRAM_LOSS_SHIM="$<TARGET_FILE:parasim_datagram_loss_shim>")
  add_dependencies(parasim_ctl_latency_bench parasim-server parasim-ctl
                   parasim_datagram_loss_shim)
endif()

# The integrator's step sizes and orders along the ARD descent, and which components set them.
add_executable(parasim_step_history step_history.cc)
target_link_libraries(parasim_step_history PRIVATE parasim_sim parasim_mission parasim_warnings)
target_compile_definitions(parasim_step_history PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Campaigns: runs per hour of `parasim campaign` on the ARD campaign, SM1 and SM2, 1 and 2 jobs,
# and the campaign machinery's cost against the runs alone.
add_executable(parasim_campaign_bench campaign_bench.cc)
target_link_libraries(parasim_campaign_bench PRIVATE parasim_app_lib parasim_campaign
                      parasim_mission parasim_sim yaml-cpp parasim_warnings)
target_compile_definitions(parasim_campaign_bench PRIVATE PARASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every program's command line is read with CLI11 (bench_cli.h: --help, bad flags exit 2).
foreach(program parasim_output_bench parasim_server_scaling_bench parasim_tick_cost_bench
                parasim_lockstep_bench parasim_fanout_bench parasim_hil_loop_bench
                parasim_ctl_latency_bench parasim_step_history parasim_campaign_bench)
  if(TARGET ${program})
    target_link_libraries(${program} PRIVATE parasim_common CLI11::CLI11)
  endif()
endforeach()
