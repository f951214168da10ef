// The solver's entry point: one case in, one result out.
//
// solve() composes the stages (geometry -> onset -> influence -> panel system ->
// rotational iteration -> forces). It is pure and deterministic: no I/O, no
// globals, no threads; the same case gives the same bits. Numerical failure is
// a status in the result, never an exception or a NaN.
#pragma once

#include <atomic>
#include <functional>

#include "shearfoil/solver/case.hpp"

namespace shearfoil::solver {

struct solve_control {
  // Called after each rotational iteration with (iteration, max |delta gamma|).
  std::function<void(int, double)> progress;
  // When set and true, the solve stops at the next iteration and returns
  // status canceled.
  const std::atomic<bool>* cancel = nullptr;
};

// Checks every value of the case against its documented range; returns an
// empty string when valid, otherwise "field: rule" for the first violation.
std::string validate(const solve_case& c);

solve_result solve(const solve_case& c, const solve_control& control = {});

}  // namespace shearfoil::solver
