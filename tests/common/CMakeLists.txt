parasim_add_test(all_finite_test SOURCES all_finite_test.cc LIBS parasim_common)
parasim_add_test(protocol_test SOURCES protocol_test.cc LIBS parasim_common)
