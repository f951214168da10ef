# Independent reference solutions (Joukowski and Karman-Trefftz airfoils in
# uniform flow and in linear shear, exact; steady Euler flow in a sheared
# headwind, spectral).
# Deliberately does NOT link the solver library.
add_library(shearfoil_test_support STATIC
  joukowski_exact.cpp
  shear_exact.cpp
  karman_trefftz_exact.cpp
  euler_reference.cpp
)
target_include_directories(shearfoil_test_support PUBLIC "${PROJECT_SOURCE_DIR}/tests")
target_compile_features(shearfoil_test_support PUBLIC cxx_std_20)

shearfoil_add_test(support_self_test
  SOURCES self_test.cpp
  LIBS shearfoil_test_support)

# XFOIL as a live peer for the viscous tests: the no-trap shim and a runner.
find_program(SHEARFOIL_XFOIL_EXECUTABLE xfoil)
add_library(shearfoil_xfoil_nofpe SHARED xfoil/nofpe.cpp)
target_link_options(shearfoil_xfoil_nofpe PRIVATE "-Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/xfoil/nofpe.map")
add_library(shearfoil_xfoil_peer STATIC xfoil/xfoil_peer.cpp)
target_include_directories(shearfoil_xfoil_peer PUBLIC "${PROJECT_SOURCE_DIR}/tests")
target_compile_features(shearfoil_xfoil_peer PUBLIC cxx_std_20)
if(NOT SHEARFOIL_XFOIL_EXECUTABLE)
  set(SHEARFOIL_XFOIL_EXECUTABLE "")
endif()
target_compile_definitions(shearfoil_xfoil_peer PRIVATE
  SHEARFOIL_XFOIL="${SHEARFOIL_XFOIL_EXECUTABLE}"
  SHEARFOIL_NOFPE="$<TARGET_FILE:shearfoil_xfoil_nofpe>")
add_dependencies(shearfoil_xfoil_peer shearfoil_xfoil_nofpe)
shearfoil_add_test(support_euler_reference_test
  SOURCES euler_reference_test.cpp
  LIBS shearfoil_test_support)
