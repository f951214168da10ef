// Rotational-iteration stage: fourth-order differences (eq. 4.10), the exact
// cell kernels of the area integral, and the vorticity transport.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shearfoil/solver/rotational.hpp"

using namespace shearfoil::solver;

TEST(Rotational, FourthOrderDifferencesConvergeAtFourthOrder) {
  auto err = [](double h) {
    std::vector<double> f;
    for (int i = 0; i < 11; ++i) f.push_back(std::sin(1.0 + i * h));
    double e = 0;
    for (int i = 0; i < 11; ++i) e = std::max(e, std::abs(fourth_order_derivative(f.data(), 1, 11, i, h) - std::cos(1.0 + i * h)));
    return e;
  };
  const double e1 = err(0.1), e2 = err(0.05);
  EXPECT_LT(e1, 1e-4);
  EXPECT_GT(e1 / e2, 12.0);  // 2^4 = 16 for a fourth-order formula
}

TEST(Rotational, CellKernelsMatchQuadratureAndEachOther) {
  const double h = 0.25;
  const vec2 c{0.1, -0.2};
  for (vec2 p : {vec2{0.1, -0.2}, vec2{0.2, -0.1}, vec2{0.5, 0.3}, vec2{-0.9, 0.05}}) {
    // midpoint quadrature on a 400 x 400 subgrid (skip the singular subcell)
    const int m = 400;
    double u = 0, v = 0, ps = 0;
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const double x = c.x - h / 2 + (a + 0.5) * h / m, y = c.y - h / 2 + (b + 0.5) * h / m;
        const double dx = p.x - x, dy = p.y - y, r2 = dx * dx + dy * dy;
        if (r2 < 1e-12) continue;
        const double w = h * h / (m * m) / (2 * std::numbers::pi);
        u -= w * dy / r2;
        v += w * dx / r2;
        ps -= w * 0.5 * std::log(r2);
      }
    const vec2 k = cell_velocity_exact(p, c, h);
    EXPECT_NEAR(k.x, u, 2e-4);
    EXPECT_NEAR(k.y, v, 2e-4);
    EXPECT_NEAR(cell_stream_exact(p, c, h), ps, 2e-4);
    // u = dpsi/dy, v = -dpsi/dx
    const double e = 1e-6;
    EXPECT_NEAR((cell_stream_exact({p.x, p.y + e}, c, h) - cell_stream_exact({p.x, p.y - e}, c, h)) / (2 * e), k.x, 1e-6);
    EXPECT_NEAR(-(cell_stream_exact({p.x + e, p.y}, c, h) - cell_stream_exact({p.x - e, p.y}, c, h)) / (2 * e), k.y, 1e-6);
  }
}

TEST(Rotational, OnsetVorticityOnTheGridMatchesTheAnalyticField) {
  const auto g = make_panels(make_airfoil(joukowski{{-0.05, 0.05}, 0.5}, 50, 50), 0.6);
  const onset_field on(gaussian_jet{3.5, 2.765, 1.0}, std::nullopt, 0.0, 10.0);
  const vorticity_grid grid(domain{}, g, on);
  double worst = 0;
  for (std::size_t k = 0; k < grid.nodes().size(); ++k)
    worst = std::max(worst, std::abs(grid.onset_vorticity()[k] - on.vorticity(grid.nodes()[k])));
  EXPECT_LT(worst, 0.05);  // h = 0.25: fourth order, |zeta0| up to 16
}

TEST(Rotational, UndisturbedStreamlinesCarryNoPerturbationVorticity) {
  // With psi equal to the onset stream function (no airfoil influence),
  // every node's upstream vorticity is its own: zeta' = 0 to interpolation
  // error. (A jet is an Euler flow, zeta0 = F(psi0); a jet plus a superposed
  // draft is not, so there the method produces zeta' even without a body.)
  const auto g = make_panels(make_airfoil(naca4{0.0, 0.0, 0.12}, 20, 20), 0.6);
  for (double alpha_deg : {0.0, 5.0}) {
    const onset_field on(gaussian_jet{2.0, 1.0, 1.0}, std::nullopt, alpha_deg * std::numbers::pi / 180, 10.0);
    const vorticity_grid grid(domain{}, g, on);
    const auto zp = grid.transport(grid.onset_psi());
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < zp.size(); ++k) {
      worst = std::max(worst, std::abs(zp[k]));
      scale = std::max(scale, std::abs(grid.onset_vorticity()[k]));
    }
    EXPECT_LT(worst, 0.01 * scale) << alpha_deg;
  }
}
