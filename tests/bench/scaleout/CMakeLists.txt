# Scale-out benchmark (PostgreSQL and SQLite job stores, several processes):
# store coordination jobs/s and end-to-end jobs/s with 2, 4, 8 worker
# processes. Not registered with CTest: run
# build/tests/bench/scaleout/shearfoil_scaleout_bench.
add_executable(shearfoil_scaleout_bench scaleout_bench.cpp)
target_link_libraries(shearfoil_scaleout_bench PRIVATE shearfoil_service)
target_compile_definitions(shearfoil_scaleout_bench PRIVATE SHEARFOIL_EXE="$<TARGET_FILE:shearfoil>"
                           SHEARFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(shearfoil_scaleout_bench shearfoil)
