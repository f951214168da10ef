# The numerical core. Depends on Eigen only: no JSON, HTTP, SQL, files, logging or threads.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(shearfoil_solver STATIC
  src/geometry.cpp
  src/onset.cpp
  src/influence.cpp
  src/panel_system.cpp
  src/rotational.cpp
  src/far_field.cpp
  src/forces.cpp
  src/solve.cpp
  src/wind_field.cpp
  src/flight.cpp
  src/boundary_layer.cpp
)
target_include_directories(shearfoil_solver PUBLIC include)
target_link_libraries(shearfoil_solver PUBLIC Eigen3::Eigen)
set_target_properties(shearfoil_solver PROPERTIES POSITION_INDEPENDENT_CODE ON)
