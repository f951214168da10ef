# shearfoil: scalar/vector potential panel method for airfoils in wind shear,
# as a pure numerical library (solver/), a service and CLI (server/), and tests.
cmake_minimum_required(VERSION 3.25)
project(shearfoil VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHEARFOIL_SOLVER_ONLY "Build only the pure solver library and its tests (proves the layering)" OFF)
option(SHEARFOIL_BUILD_TESTS "Build the tests" ON)
option(SHEARFOIL_BUILD_BENCH "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

add_subdirectory(solver)
if(NOT SHEARFOIL_SOLVER_ONLY)
  add_subdirectory(server)
endif()
if(SHEARFOIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
