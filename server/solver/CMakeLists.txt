# Adapters around SUNDIALS: IDA for the DAE, KINSOL for trim.
add_library(parasim_solver
  ida_integrator.cc
  kinsol_solver.cc
)
target_link_libraries(parasim_solver
  PUBLIC parasim_common
  PRIVATE SUNDIALS::ida SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense parasim_warnings)
