#!/usr/bin/env bash
# The checks CI runs after the README's test command (scripts/test.sh, itself
# built with warnings as errors by .ci/run; SHEARFOIL_CMAKE_ARGS passes its
# options, warnings as errors and ccache, on to these builds):
#   1. the solver alone (-DSHEARFOIL_SOLVER_ONLY=ON, warnings as errors) in
#      build-solver-only/, all of its tests: proves the solver builds without
#      the server's dependencies;
#   2. a Debug build with AddressSanitizer + UndefinedBehaviorSanitizer in
#      build-sanitize/ (NDEBUG off, so Eigen's assertions are on; -O1 keeps the
#      numerical tests fast enough), running the unit and API test executables.
#      Left out there, to bound CI time (they run in the Release pass): the
#      multi-process tests (service_process_test, service_workers_test), the
#      fuzz and hostile-traffic tests, the Euler reference solvers and the
#      browser test.
# Prints the wall time of each step. Assumes scripts/setup.sh has run.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${SHEARFOIL_JOBS:-2}"
step_start=$SECONDS
elapsed() { echo "ci_checks: $1 took $((SECONDS - step_start)) s"; step_start=$SECONDS; }

cmake -S . -B build-solver-only -DCMAKE_BUILD_TYPE=Release -DSHEARFOIL_SOLVER_ONLY=ON \
      -DSHEARFOIL_WERROR=ON -DSHEARFOIL_BUILD_BENCH=OFF ${SHEARFOIL_CMAKE_ARGS:-} >/dev/null
cmake --build build-solver-only -j "$jobs"
ctest --test-dir build-solver-only --output-on-failure -j "$jobs" --timeout 900
elapsed "solver-only build and tests"

sanitized_tests=(
  support_self_test
  solver_geometry_test solver_coordinates_test solver_influence_test
  solver_rotational_test solver_datum_test
  solver_exact_solutions_test solver_seed_results_test solver_properties_test
  solver_wind_field_test solver_flight_test solver_station_rotational_test
  solver_boundary_layer_test solver_viscous_test solver_cp_smoothness_test
  contract_test contract_cli_test
  service_job_store_test service_units_test service_api_test service_sweep_api_test
)
# Warnings as errors are the Release build's check (build/ and
# build-solver-only/); the instrumented -O1 code draws other, spurious
# diagnostics from GCC, so -DSHEARFOIL_WERROR=OFF here, after the caller's
# arguments.
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
      -DSHEARFOIL_SANITIZE=ON -DSHEARFOIL_BUILD_BENCH=OFF ${SHEARFOIL_CMAKE_ARGS:-} \
      -DSHEARFOIL_WERROR=OFF >/dev/null
cmake --build build-sanitize -j "$jobs" --target shearfoil "${sanitized_tests[@]}"
elapsed "sanitizer build"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${sanitized_tests[@]}"; do
  exe=$(find build-sanitize/tests -type f -name "$t" -perm -u+x | head -n 1)
  [[ -n "$exe" ]] || { echo "ci_checks: $t was not built" >&2; exit 1; }
  echo "ci_checks: $t (sanitized)"
  (cd "$(dirname "$exe")" && "./$t" --gtest_brief=1)
done
elapsed "sanitized tests"
