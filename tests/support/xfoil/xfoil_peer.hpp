// XFOIL as a live test peer: runs Debian's xfoil 6.99 in batch on given
// coordinates (re-paneled by XFOIL's PANE, 160 nodes) and reads its polar file.
// Used by the viscous tests to compare Cl, Cd, Cm and transition.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shearfoil::test {

struct xfoil_point {
  double alpha = 0, cl = 0, cd = 0, cdp = 0, cm = 0, xtr_top = 1, xtr_bot = 1;
};

struct xfoil_request {
  std::vector<std::pair<double, double>> points;  // Selig order: TE -> upper -> LE -> lower -> TE
  double reynolds = 1e6;
  double ncrit = 9.0;
  std::optional<double> xtr_top, xtr_bot;  // forced transition x/c
  std::vector<double> alphas_deg;
  bool viscous = true;
};

// The converged points (XFOIL leaves out those that do not converge). Throws
// std::runtime_error when xfoil cannot be run.
std::vector<xfoil_point> run_xfoil(const xfoil_request& r);

// The paths the build found (empty when missing).
std::string xfoil_executable();

}  // namespace shearfoil::test
