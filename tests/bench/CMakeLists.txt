# The benchmark programs' command lines (bench/bench_cli.h): --help, unknown flags and values a
# flag does not allow, run as a user runs them. Added from the root after bench/, whose targets
# it names.
set(programs parasim_sm1_bench parasim_sm2_bench parasim_output_bench
             parasim_server_scaling_bench parasim_tick_cost_bench parasim_lockstep_bench
             parasim_fanout_bench parasim_hil_loop_bench parasim_ctl_latency_bench
             parasim_step_history parasim_campaign_bench)
set(program_args)
foreach(program ${programs})
  if(TARGET ${program})
    list(APPEND program_args "${program}=$<TARGET_FILE:${program}>")
  endif()
endforeach()
add_test(NAME BenchCommandLineTest
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_cli_test.py ${program_args})
set_tests_properties(BenchCommandLineTest PROPERTIES TIMEOUT 300)

# The datagram-loss shim that parasim_ctl_latency_bench --loss preloads.
if(TARGET parasim_datagram_loss_shim)
  add_test(NAME DatagramLossShimTest
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/datagram_loss_shim_test.py
                   $<TARGET_FILE:parasim_datagram_loss_shim>)
  set_tests_properties(DatagramLossShimTest PROPERTIES TIMEOUT 120)
endif()
