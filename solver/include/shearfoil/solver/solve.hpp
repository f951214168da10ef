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

class onset_model;

struct solve_control {
  // Called after each rotational iteration with (iteration, max |delta gamma|).
  std::function<void(int, double)> progress;
  // When set and true, the solve stops and returns status canceled. It is
  // read inside every long loop (grid set-up, influence at the grid nodes,
  // each iteration's area integrals and stream function, the angles of a
  // polar), so a solve stops within a few milliseconds of it; the panel
  // system reads it between its N^2 influence coefficients and each of its
  // two N x N LU factorisations, which run to their end (hundredths of a
  // second at 300 panels, about 0.1 s at 1200, growing as N^3). The caller sets it for any reason (a cancel, a
  // deadline, a shutdown): the solver does not know which.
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
  friend prepared_airfoil prepare(const solve_case&, solve_status&, std::string&, const std::atomic<bool>*);
  friend void prepare_grid(prepared_airfoil&, const domain&, bool, const std::atomic<bool>*);
  friend solve_result solve(const prepared_airfoil&, const solve_case&, const onset_model&, const solve_control&);
};

// Prepares the airfoil of `c` (its shape, panels and control point); status is
// ok, bad_input, bad_geometry or singular, with a message.
// `cancel` raised during the panel system's set-up: status canceled.
prepared_airfoil prepare(const solve_case& c, solve_status& status, std::string& message,
                         const std::atomic<bool>* cancel = nullptr);

// Also prepares the parts of a rotational solve that depend only on the airfoil
// and the square d (the grid, its kernel tables, the panels' influence at the
// nodes and the cells' at the control points: about 40% of a station solve),
// for many rotational solves over the same square. Solves whose
// c.grid_domain equals d use them; the results are the same bits as without.
// with_field also prepares the panels' velocities at the nodes (want_field).
// When `cancel` becomes true it stops and leaves the airfoil without a grid.
void prepare_grid(prepared_airfoil& airfoil, const domain& d, bool with_field = false,
                  const std::atomic<bool>* cancel = nullptr);

// Solves `c` with an airfoil prepared from a case with the same shape, panels
// and control point (the caller's responsibility).
solve_result solve(const prepared_airfoil& airfoil, const solve_case& c, const solve_control& control = {});

// Same with the onset given as a model (a station in a wind field: flight.hpp)
// instead of c.onset and c.vertical_draft, which are ignored. The model is in
// airfoil coordinates with the attitude already applied; c.alpha_deg still
// says along which direction Cl and Cd are resolved (lift normal to
// (cos alpha, sin alpha)). validate(c) is the caller's responsibility.
solve_result solve(const prepared_airfoil& airfoil, const solve_case& c, const onset_model& onset,
                   const solve_control& control = {});

// An angle-of-attack polar: one factorisation, one result per angle (each as
// solve() would give it). Progress reports (angles done, 0).
std::vector<solve_result> solve_polar(const solve_case& c, const std::vector<double>& alphas_deg,
                                      const solve_control& control = {});

}  // namespace shearfoil::solver
