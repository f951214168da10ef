// The cost model: an estimate, before a case is accepted, of the work it asks
// for, in seconds of one core of the machine the constants were measured on
// (2-core Debian 12 VM, Release build), so that a short request cannot occupy
// a worker for hours. It is a bound, not a forecast: it assumes every
// rotational iteration up to iteration.max runs (a case that converges
// earlier costs less).
//
// Terms, with N panels, G grid nodes per side (P = G^2 N node-panel pairs),
// I = iteration.max and S solves (1, the angles of a polar, the stations x
// altitudes of a flight):
//   panels  N^2 influence coefficients and two N x N LU factorisations
//   grid    (rotational onsets and output.field) blocked nodes, the panels'
//           stream function at the nodes and the cells' velocity at the
//           control points: proportional to P
//   per iteration: matrix products of size P while those fit in memory
//           (P <= 2e6), direct sums of size P beyond (about 40x dearer), and
//           three grid convolutions of (2G-1)^2 log(2G-1)
// A polar and a flight prepare the airfoil and the grid once and solve S
// times. The service rejects (422) a case whose estimate exceeds its per-job
// budget (--max-job-cost) and a batch whose total exceeds --max-batch-cost,
// naming the fields that drive the estimate.
#pragma once

#include <string>
#include <vector>

#include "contract/case_json.hpp"

namespace shearfoil::contract {

struct cost_estimate {
  double seconds = 0.0;  // the estimate (core-seconds)
  int panels = 0;
  int grid = 0;           // 0 when the case needs no grid
  int iterations = 1;     // iteration.max for rotational cases, 1 otherwise
  int solves = 1;         // angles or stations of a sweep
};

inline constexpr double default_max_job_cost = 600.0;    // core-seconds (10 core-minutes)
inline constexpr double default_max_batch_cost = 3000.0;  // core-seconds

// The estimate of a parsed case (one without errors; otherwise zero).
cost_estimate estimate_cost(const parsed_case& c);

// One error per field that drives the estimate (/panels, /domain/grid,
// /iteration/max, /sweep/alpha_deg or /sweep/x and /sweep/altitudes), each
// saying the estimate, the budget and the flag that sets it; empty when the
// estimate is within max_cost. `prefix` is prepended to each pointer (a batch
// item's "/cases/3").
std::vector<field_error> over_budget(const parsed_case& c, const cost_estimate& e, double max_cost,
                                     const std::string& prefix = "");

}  // namespace shearfoil::contract
