# Solver tests: one executable per stage plus the validation suites against
# exact solutions and the dissertation's published numbers.
foreach(t geometry influence rotational exact_solutions)
  shearfoil_add_test(solver_${t}_test
    SOURCES test_${t}.cpp
    LIBS shearfoil_solver shearfoil_test_support)
endforeach()
