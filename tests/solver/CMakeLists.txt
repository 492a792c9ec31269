parasim_add_test(ida_integrator_test SOURCES ida_integrator_test.cc LIBS parasim_solver)
parasim_add_test(kinsol_solver_test SOURCES kinsol_solver_test.cc LIBS parasim_solver)
parasim_add_test(gauss_jordan_dense_linear_solver_test
                 SOURCES gauss_jordan_dense_linear_solver_test.cc
                 LIBS parasim_solver SUNDIALS::nvecserial SUNDIALS::sunmatrixdense)
parasim_add_test(serial_vector_ops_test SOURCES serial_vector_ops_test.cc
                 LIBS parasim_solver SUNDIALS::nvecserial)
