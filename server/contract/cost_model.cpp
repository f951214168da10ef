// The cost model (see cost_model.hpp): constants measured with `shearfoil
// solve` on the 2-core test machine (tests/bench/hostile_bench.cpp prints the
// estimate next to the measured time for a few cases).
#include "contract/cost_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "shearfoil/solver/onset.hpp"

namespace shearfoil::contract {

namespace {

// Seconds per unit of each term.
constexpr double per_influence = 6e-8;         // one panel-panel coefficient pair
constexpr double per_lu_flop = 1.5e-9;         // N^3 of the two factorisations
constexpr double per_grid_pair = 4e-7;         // grid set-up, per node-panel pair
constexpr double per_pair_product = 4e-9;      // iteration, precomputed matrices
constexpr double per_pair_direct = 1.6e-7;     // iteration, direct sums
constexpr double per_solve_pair = 1e-7;        // each solve's fixed part on the grid
constexpr double per_fft_op = 3e-9;            // per (2G-1)^2 log2(2G-1) of a convolution
constexpr double precomputed_pairs = 2e6;      // solve.cpp's max_precomputed_stream

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, x < 10 ? "%.2g" : "%.0f", x);
  return buf;
}

}  // namespace

cost_estimate estimate_cost(const parsed_case& c) {
  cost_estimate e;
  if (!c.value) {
    e.seconds = 0.0;
    return e;
  }
  const solver::solve_case& s = *c.value;
  const double n = s.panels.lower + s.panels.upper;
  e.panels = static_cast<int>(n);
  bool rotational = false;
  if (c.wind) {
    rotational = c.wind->model_kind == solver::station_model::rotational;
  } else {
    rotational = !solver::onset_field(s.onset, s.vertical_draft, 0.0, s.grid_domain.size).constant_vorticity();
  }
  const bool grid = rotational || (s.want_field && c.kind == case_kind::single);
  if (c.kind == case_kind::polar) e.solves = static_cast<int>(std::max<std::size_t>(c.sweep.alphas_deg.size(), 1));
  if (c.kind == case_kind::flight)
    e.solves = static_cast<int>(std::max<std::size_t>(c.sweep.x.size() * c.sweep.altitudes.size(), 1));
  e.iterations = rotational ? s.iterate.max : 1;
  e.grid = grid ? s.grid_domain.grid : 0;

  double t = per_influence * n * n + per_lu_flop * n * n * n;
  if (grid) {
    const double g = s.grid_domain.grid, pairs = g * g * n;
    const double m = 2.0 * g - 1.0;
    t += per_grid_pair * pairs;
    const double per_iteration = (pairs <= precomputed_pairs ? per_pair_product : per_pair_direct) * pairs +
                                 3.0 * per_fft_op * 40.0 * m * m * std::log2(m);
    t += e.solves * (per_solve_pair * pairs + e.iterations * per_iteration);
  } else {
    t += e.solves * per_influence * n * n;  // right-hand sides and surface speeds
  }
  e.seconds = t;
  return e;
}

std::vector<field_error> over_budget(const parsed_case& c, const cost_estimate& e, double max_cost,
                                     const std::string& prefix) {
  std::vector<field_error> out;
  if (!c.value || !(e.seconds > max_cost)) return out;
  const std::string head = "estimated cost " + number(e.seconds) + " core-seconds exceeds the budget of " +
                           number(max_cost) + " per job (--max-job-cost); ";
  out.push_back({prefix + "/panels", head + "panels " + std::to_string(e.panels) + " enter as N^2 and N^3"});
  if (e.grid > 0) {
    out.push_back({prefix + "/domain/grid", head + "domain.grid " + std::to_string(e.grid) + " enters as G^2"});
    if (e.iterations > 1)
      out.push_back({prefix + "/iteration/max", head + "iteration.max " + std::to_string(e.iterations) +
                                                    " is counted in full"});
  }
  if (c.kind == case_kind::polar)
    out.push_back({prefix + "/sweep/alpha_deg", head + std::to_string(e.solves) + " angles, each a solve"});
  if (c.kind == case_kind::flight)
    out.push_back({prefix + "/sweep/x", head + std::to_string(e.solves) + " stations x altitudes, each a solve"});
  return out;
}

}  // namespace shearfoil::contract
