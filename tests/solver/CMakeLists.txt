# Solver tests: one executable per stage plus the validation suites against
# exact solutions and the dissertation's published numbers.
foreach(t geometry coordinates influence rotational datum exact_solutions seed_results properties euler_reference cp_smoothness)
  shearfoil_add_test(solver_${t}_test
    SOURCES test_${t}.cpp
    LIBS shearfoil_solver shearfoil_test_support)
endforeach()
find_package(nlohmann_json 3.11 REQUIRED)
target_link_libraries(solver_seed_results_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(solver_seed_results_test PRIVATE
  SHEARFOIL_SEED_RESULTS="${CMAKE_CURRENT_SOURCE_DIR}/data/seed-results.json")
shearfoil_add_test(solver_wind_field_test SOURCES test_wind_field.cpp LIBS shearfoil_solver)
shearfoil_add_test(solver_flight_test SOURCES test_flight.cpp LIBS shearfoil_solver)
shearfoil_add_test(solver_station_rotational_test SOURCES test_station_rotational.cpp LIBS shearfoil_solver)
shearfoil_add_test(solver_boundary_layer_test SOURCES test_boundary_layer.cpp LIBS shearfoil_solver)
shearfoil_add_test(solver_viscous_xfoil_test SOURCES test_viscous_xfoil.cpp LIBS shearfoil_solver shearfoil_xfoil_peer)
shearfoil_add_test(solver_naca5_test SOURCES test_naca5.cpp LIBS shearfoil_solver shearfoil_xfoil_peer)
shearfoil_add_test(solver_viscous_test SOURCES test_viscous.cpp LIBS shearfoil_solver)
