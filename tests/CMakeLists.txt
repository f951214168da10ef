# Tests: one executable per module, registered with CTest. Each subfolder owns
# its CMakeLists.txt; folders that are not there yet are skipped.
find_package(GTest REQUIRED)
include(GoogleTest)

# shearfoil_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable.
function(shearfoil_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(sub support solver contract service web)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt")
    if(SHEARFOIL_SOLVER_ONLY AND NOT sub MATCHES "^(support|solver)$")
      continue()
    endif()
    add_subdirectory(${sub})
  endif()
endforeach()
if(SHEARFOIL_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
