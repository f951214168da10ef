# Load benchmark of `shearfoil serve` (loopback only, bounded): end-to-end
# jobs/s, POST latency, listing and claim latency with 100 000 finished jobs,
# RSS. Not registered with CTest: run build/tests/bench/load/shearfoil_load.
add_executable(shearfoil_load load.cpp)
target_link_libraries(shearfoil_load PRIVATE shearfoil_service)
target_compile_definitions(shearfoil_load PRIVATE SHEARFOIL_EXE="$<TARGET_FILE:shearfoil>")
add_dependencies(shearfoil_load shearfoil)
