# Adapters around SUNDIALS: IDA for the DAE, KINSOL for trim.
add_library(parasim_solver
  gauss_jordan_dense_linear_solver.cc
  ida_integrator.cc
  kinsol_solver.cc
  serial_vector_ops.cc
)
target_link_libraries(parasim_solver
  PUBLIC parasim_common
  PRIVATE SUNDIALS::ida SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense Eigen3::Eigen parasim_warnings)
