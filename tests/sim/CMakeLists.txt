parasim_add_test(simulation_test SOURCES simulation_test.cc LIBS parasim_sim)
parasim_add_test(trim_test SOURCES trim_test.cc LIBS parasim_sim)
