// The solver's entry point: one case in, one result out.
//
// solve() composes the stages (geometry -> onset -> influence -> panel system ->
// rotational iteration -> forces). It is pure and deterministic: no I/O, no
// globals, no threads; the same case gives the same bits. Numerical failure is
// a status in the result, never an exception or a NaN.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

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

// The parts of a solve that depend only on the airfoil, its paneling and the
// control point: geometry, influence matrices and their LU factors. One
// prepared airfoil serves any onset, angle, domain and reference (a polar, a
// flight through a wind field) without refactorising.
class prepared_airfoil {
 public:
  prepared_airfoil();
  ~prepared_airfoil();
  prepared_airfoil(prepared_airfoil&&) noexcept;
  prepared_airfoil& operator=(prepared_airfoil&&) noexcept;
  bool ready() const { return ready_; }

 private:
  struct impl;
  std::unique_ptr<impl> p_;
  bool ready_ = false;
  friend prepared_airfoil prepare(const solve_case&, solve_status&, std::string&);
  friend solve_result solve(const prepared_airfoil&, const solve_case&, const solve_control&);
};

// Prepares the airfoil of `c` (its shape, panels and control point); status is
// ok, bad_input, bad_geometry or singular, with a message.
prepared_airfoil prepare(const solve_case& c, solve_status& status, std::string& message);

// Solves `c` with an airfoil prepared from a case with the same shape, panels
// and control point (the caller's responsibility).
solve_result solve(const prepared_airfoil& airfoil, const solve_case& c, const solve_control& control = {});

// An angle-of-attack polar: one factorisation, one result per angle (each as
// solve() would give it). Progress reports (angles done, 0).
std::vector<solve_result> solve_polar(const solve_case& c, const std::vector<double>& alphas_deg,
                                      const solve_control& control = {});

}  // namespace shearfoil::solver
