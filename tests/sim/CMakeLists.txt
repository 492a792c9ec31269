parasim_add_test(simulation_test SOURCES simulation_test.cc LIBS parasim_sim)
parasim_add_test(trim_test SOURCES trim_test.cc LIBS parasim_sim)
parasim_add_test(sm2_simulation_test SOURCES sm2_simulation_test.cc LIBS parasim_sim)
parasim_add_test(sm1_suspension_test SOURCES sm1_suspension_test.cc LIBS parasim_sim)
