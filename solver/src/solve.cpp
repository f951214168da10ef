// TEMPORARY scaffold while the solver is written (replaced in the next commits).
#include "shearfoil/solver/solve.hpp"
namespace shearfoil::solver {
const char* to_string(solve_status s) {
  switch (s) {
    case solve_status::ok: return "ok";
    case solve_status::not_converged: return "not_converged";
    case solve_status::canceled: return "canceled";
    case solve_status::bad_input: return "bad_input";
    case solve_status::bad_geometry: return "bad_geometry";
    case solve_status::singular: return "singular";
  }
  return "unknown";
}
std::string validate(const solve_case&) { return {}; }
solve_result solve(const solve_case&, const solve_control&) {
  solve_result r; r.status = solve_status::bad_input; r.message = "solver not yet implemented"; return r;
}
}
