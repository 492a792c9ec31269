# One smoke run of a harness (tests/fuzz/CMakeLists.txt): FUZZER over the seed corpus CORPUS for
# RUNS runs, new inputs going to the emptied folder SCRATCH; fails with the fuzzer's failure.
#   cmake -DFUZZER=... -DCORPUS=... -DSCRATCH=... -DRUNS=... [-DDICT=...] -P smoke.cmake
file(REMOVE_RECURSE "${SCRATCH}")
file(MAKE_DIRECTORY "${SCRATCH}")
set(dict_flag)
if(DICT)
  set(dict_flag "-dict=${DICT}")
endif()
# -seed: the same mutations every time; -timeout: an input that takes 10 s is a hang;
# -max_total_time: a cap for a slow machine (the runs normally end well before).
execute_process(
  COMMAND "${FUZZER}" -runs=${RUNS} -seed=1 -timeout=10 -max_total_time=90 -rss_limit_mb=2048
          -print_final_stats=1 ${dict_flag} "${SCRATCH}" "${CORPUS}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (exit ${rc}); the input is in the output above")
endif()
