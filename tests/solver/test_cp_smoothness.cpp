// Smoothness of the surface pressure: no panel-to-panel oscillation of Cp along
// either surface, measured as max |second difference of Cp| over the surface
// divided by the surface's Cp range. For a smooth surface on cosine spacing this
// falls as the panels are refined (about 4x per doubling); a kink or notch in the
// geometry, such as a trailing edge closed by moving its last point, makes it
// grow instead. Checked for the NACA sections with both trailing edges, the
// cusped Joukowski, in uniform flow and in a rotational (Gaussian jet) onset,
// with the Kutta property (equal trailing-edge speeds) kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "shearfoil/solver.hpp"

using namespace shearfoil::solver;

namespace {
// max_i |Cp_{i+1} - 2 Cp_i + Cp_{i-1}| / (max Cp - min Cp) along one surface.
double roughness(const std::vector<double>& cp) {
  if (cp.size() < 3) return 0.0;
  double worst = 0.0;
  for (std::size_t i = 1; i + 1 < cp.size(); ++i) worst = std::max(worst, std::abs(cp[i + 1] - 2.0 * cp[i] + cp[i - 1]));
  const auto [lo, hi] = std::minmax_element(cp.begin(), cp.end());
  return worst / (*hi - *lo);
}

struct smooth_case {
  std::string name;
  airfoil shape;
  double alpha_deg;
  headwind onset;
  // Bounds on the roughness of (upper, lower) at 100, 200 and 400 panels: the
  // measured values times 1.2 (the largest second differences sit in the
  // leading-edge suction peak, where Cp is steepest, once the trailing edge is
  // smooth).
  double upper[3], lower[3];
};

solve_result run(const smooth_case& s, int panels) {
  solve_case c;
  c.shape = s.shape;
  c.panels.lower = c.panels.upper = panels / 2;
  c.alpha_deg = s.alpha_deg;
  c.onset = s.onset;
  return solve(c);
}

naca4 naca(double m, double p, naca_trailing_edge te) {
  naca4 n;
  n.camber = m;
  n.camber_position = p;
  n.thickness = 0.12;
  n.trailing_edge = te;
  return n;
}

const gaussian_jet appendix_e_jet{3.5, 2.765, 1.0};
const joukowski cambered_joukowski{{-0.05, 0.05}, 0.5};
const joukowski symmetric_joukowski{{-0.092376, 0.0}, 1.092376};
// Kutta (eq. 4.8, extrapolated to the edge): the signed surface speeds of the
// last two panels on each side, extrapolated linearly in arc length from their
// midpoints to the trailing edge, sum to zero.
double kutta_residual(const solve_result& r) {
  const int n = static_cast<int>(r.vs.size());
  const auto len = [&](int j) { return std::hypot(r.nodes[j + 1].x - r.nodes[j].x, r.nodes[j + 1].y - r.nodes[j].y); };
  const auto edge = [](double v0, double v1, double l0, double l1) {
    const double d0 = 0.5 * l0, d1 = l0 + 0.5 * l1;
    return v0 + (v0 - v1) * d0 / (d1 - d0);
  };
  return edge(r.vs[0], r.vs[1], len(0), len(1)) + edge(r.vs[n - 1], r.vs[n - 2], len(n - 1), len(n - 2));
}
}  // namespace

class CpSmoothness : public ::testing::TestWithParam<smooth_case> {};

TEST_P(CpSmoothness, SecondDifferencesBoundedAndFallingWithRefinement) {
  const smooth_case& s = GetParam();
  const int counts[3] = {100, 200, 400};
  double ru[3], rl[3];
  for (int k = 0; k < 3; ++k) {
    const solve_result r = run(s, counts[k]);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    ru[k] = roughness(r.upper.cp);
    rl[k] = roughness(r.lower.cp);
    EXPECT_LT(ru[k], s.upper[k]) << s.name << " upper, N " << counts[k];
    EXPECT_LT(rl[k], s.lower[k]) << s.name << " lower, N " << counts[k];
    EXPECT_NEAR(kutta_residual(r), 0.0, 1e-9 * std::abs(r.vs.front())) << s.name << " N " << counts[k];
  }
  // Refinement smooths (a notch or kink in the surface makes it grow instead).
  EXPECT_LT(ru[2], ru[0]) << s.name;
  EXPECT_LT(rl[2], rl[0]) << s.name;
}

// Bounds: measured roughness times 1.2 (see smooth_case). Before the trailing
// edges were fixed, NACA 0012 standard_closed measured 0.45 / 0.90 (100),
// 0.99 / 1.34 (200), 1.52 / 1.46 (400), and the cambered Joukowski 0.25 / 0.34,
// 0.067 / 0.11, 0.070 / 0.12 (a last-panel jump at the cusp).
INSTANTIATE_TEST_SUITE_P(
    Sections, CpSmoothness,
    ::testing::Values(
        smooth_case{"naca0012_standard", naca(0, 0, naca_trailing_edge::standard_closed), 4.0, uniform_flow{1.0},
                    {0.312, 0.074, 0.018}, {0.407, 0.139, 0.040}},
        smooth_case{"naca0012_closed_form", naca(0, 0, naca_trailing_edge::closed_form), 4.0, uniform_flow{1.0},
                    {0.311, 0.073, 0.017}, {0.405, 0.138, 0.040}},
        smooth_case{"naca2412_standard", naca(0.02, 0.4, naca_trailing_edge::standard_closed), 4.0, uniform_flow{1.0},
                    {0.317, 0.071, 0.071}, {0.416, 0.159, 0.063}},
        smooth_case{"naca2412_closed_form", naca(0.02, 0.4, naca_trailing_edge::closed_form), 4.0, uniform_flow{1.0},
                    {0.316, 0.071, 0.070}, {0.415, 0.159, 0.062}},
        smooth_case{"joukowski_symmetric", symmetric_joukowski, 4.0, uniform_flow{1.0},
                    {0.324, 0.079, 0.020}, {0.390, 0.135, 0.039}},
        smooth_case{"joukowski_cambered", cambered_joukowski, 0.0, uniform_flow{1.0},
                    {0.104, 0.103, 0.074}, {0.264, 0.102, 0.038}},
        smooth_case{"naca0012_standard_jet", naca(0, 0, naca_trailing_edge::standard_closed), 0.0, appendix_e_jet,
                    {0.091, 0.056, 0.020}, {0.090, 0.056, 0.020}},
        // Bounds re-measured under the default (stagnation-height) datum that
        // landed with this test: 0.088 / - / 0.059 upper, 0.214 / - / - lower.
        // With Cp at the panel midpoints (panel_system.hpp) the upper surface at
        // 200 panels measures 0.0967 (0.0995 / 0.0967 / 0.0681 upper, 0.230 /
        // 0.091 / 0.033 lower): its bound is that times 1.2.
        smooth_case{"joukowski_appendix_e", cambered_joukowski, 0.0, appendix_e_jet,
                    {0.106, 0.116, 0.071}, {0.257, 0.136, 0.049}}),
    [](const auto& info) { return info.param.name; });
