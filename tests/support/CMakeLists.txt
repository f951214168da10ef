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
shearfoil_add_test(support_euler_reference_test
  SOURCES euler_reference_test.cpp
  LIBS shearfoil_test_support)
