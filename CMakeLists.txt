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

option(SHEARFOIL_WERROR "Treat compiler warnings as errors (ON in CI)" OFF)
option(SHEARFOIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (use with Debug, where Eigen's assertions are on)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(SHEARFOIL_WERROR)
  add_compile_options(-Werror)
endif()
if(SHEARFOIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(solver)
if(NOT SHEARFOIL_SOLVER_ONLY)
  add_subdirectory(server)
endif()
if(SHEARFOIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
