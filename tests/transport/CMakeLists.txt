parasim_add_test(key_expr_test SOURCES key_expr_test.cc LIBS parasim_key_expr)
parasim_add_test(qos_test SOURCES qos_test.cc LIBS parasim_transport)
parasim_add_test(topics_test SOURCES topics_test.cc LIBS parasim_transport)
