# Benchmarks (Google Benchmark). Not part of ctest: speed is measured here,
# never asserted by timed tests. Run: build/tests/bench/solver_bench
find_package(benchmark REQUIRED)
add_executable(solver_bench solver_bench.cpp)
target_link_libraries(solver_bench PRIVATE shearfoil_solver benchmark::benchmark)
# The contract's schema validation and case parsing (validate_instructions.sh
# counts its instructions with callgrind).
if(NOT SHEARFOIL_SOLVER_ONLY)
  add_executable(contract_bench contract_bench.cpp)
  target_link_libraries(contract_bench PRIVATE shearfoil_contract benchmark::benchmark)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/load/CMakeLists.txt" AND NOT SHEARFOIL_SOLVER_ONLY)
  add_subdirectory(load)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/hostile/CMakeLists.txt" AND NOT SHEARFOIL_SOLVER_ONLY)
  add_subdirectory(hostile)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/scaleout/CMakeLists.txt" AND NOT SHEARFOIL_SOLVER_ONLY)
  add_subdirectory(scaleout)
endif()
