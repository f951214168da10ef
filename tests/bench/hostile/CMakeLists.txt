# Hostile-client benchmark (loopback only, bounded): how long /healthz takes
# to answer under each attack of the hostile suites, and the server's RSS.
# Not registered with CTest: run build/tests/bench/hostile/shearfoil_hostile_bench.
find_package(GTest REQUIRED)
add_executable(shearfoil_hostile_bench hostile_bench.cpp)
target_include_directories(shearfoil_hostile_bench PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_link_libraries(shearfoil_hostile_bench PRIVATE shearfoil_service GTest::gtest)
target_compile_definitions(shearfoil_hostile_bench PRIVATE SHEARFOIL_EXE="$<TARGET_FILE:shearfoil>"
                           SHEARFOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
