// Influence stage: closed-form panel integrals against numerical quadrature,
// Appendix B self terms as limits, and the stream functions' consistency
// with the velocities (u = dpsi/dy, v = -dpsi/dx).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "shearfoil/solver/influence.hpp"

using namespace shearfoil::solver;

namespace {
panel_geometry foil(int lower = 20, int upper = 20, double rcp = 0.6) {
  return make_panels(make_airfoil(naca4{0.02, 0.4, 0.12}, lower, upper), rcp);
}
// int_j grad ln r ds by composite Gauss-Legendre on many subintervals.
vec2 quadrature(const panel_geometry& g, int j, vec2 p) {
  const int m = 4000;
  double u = 0, v = 0;
  for (int k = 0; k < m; ++k) {
    const double s = (k + 0.5) / m * g.length[j];
    const double qx = g.nodes[j].x + s * g.cos_t[j], qy = g.nodes[j].y + s * g.sin_t[j];
    const double dx = p.x - qx, dy = p.y - qy, r2 = dx * dx + dy * dy;
    u += dx / r2 * g.length[j] / m;
    v += dy / r2 * g.length[j] / m;
  }
  return {u, v};
}
}  // namespace

TEST(Influence, SourceVelocityMatchesQuadrature) {
  const auto g = foil();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 2.0);
  for (int t = 0; t < 50; ++t) {
    const vec2 p{U(rng), U(rng)};
    const int j = t % g.size();
    if (std::hypot(p.x - g.control[j].x, p.y - g.control[j].y) < 0.2) continue;
    const vec2 a = source_velocity(g, j, p), b = quadrature(g, j, p);
    EXPECT_NEAR(a.x, b.x, 1e-6);
    EXPECT_NEAR(a.y, b.y, 1e-6);
  }
}

TEST(Influence, SelfTermsAreTheOutsideLimitsOfAppendixB) {
  const auto g = foil();
  const auto m = control_point_influence(g);
  for (int i : {0, 7, 20, 33, 39}) {
    const vec2 c = g.control[i], n = g.normal(i), t = g.tangent(i);
    const vec2 p{c.x + 1e-9 * n.x, c.y + 1e-9 * n.y};
    const vec2 v = source_velocity(g, i, p);
    EXPECT_NEAR(v.x * n.x + v.y * n.y, m.In(i, i), 1e-6) << i;
    EXPECT_NEAR(v.x * t.x + v.y * t.y, m.It(i, i), 1e-6) << i;
    EXPECT_NEAR(m.In(i, i), std::numbers::pi, 1e-15);
    // Control points at mid-panel: the principal value vanishes.
    EXPECT_NEAR(m.It(i, i), 0.0, 1e-12);
  }
  // The vortex system's collocation points, RCP = 0.6 from the leading-edge
  // end: ln(0.4/0.6) on the lower surface (panel runs TE -> LE), ln(0.6/0.4)
  // on the upper; off-diagonal terms are the field velocity there.
  const Eigen::MatrixXd itc = collocation_tangential_influence(g);
  for (int i : {0, 7, 20, 33, 39}) {
    const vec2 k = g.collocation[i], n = g.normal(i), t = g.tangent(i);
    const vec2 v = source_velocity(g, i, {k.x + 1e-9 * n.x, k.y + 1e-9 * n.y});
    EXPECT_NEAR(v.x * t.x + v.y * t.y, itc(i, i), 1e-6) << i;
    EXPECT_NEAR(itc(i, i), i < g.lower ? std::log(0.4 / 0.6) : std::log(0.6 / 0.4), 1e-12);
    const int j = (i + 5) % g.size();
    const vec2 w = source_velocity(g, j, k);
    EXPECT_NEAR(itc(i, j), w.x * t.x + w.y * t.y, 1e-15) << i;
  }
}

TEST(Influence, StreamFunctionsDifferentiateToVelocities) {
  const auto g = foil();
  const vec2 c = interior_point(g);
  const double h = 1e-5;
  for (vec2 p : {vec2{-0.5, 0.3}, vec2{0.5, 0.3}, vec2{1.5, -0.02}, vec2{0.3, -0.2}, vec2{2.0, 0.04}}) {
    for (int j : {0, 5, 19, 20, 39}) {
      // The source part is measured from the direction of p - c, i.e. it also
      // holds a sink of strength l at c; remove it to compare with the panel.
      auto psi = [&](vec2 q) {
        panel_stream s = unit_stream(g, j, q, c);
        s.source += g.length[j] * std::atan2(q.y - c.y, q.x - c.x);
        return s;
      };
      const double us = (psi({p.x, p.y + h}).source - psi({p.x, p.y - h}).source) / (2 * h);
      const double vs = -(psi({p.x + h, p.y}).source - psi({p.x - h, p.y}).source) / (2 * h);
      const double uv = (psi({p.x, p.y + h}).vortex - psi({p.x, p.y - h}).vortex) / (2 * h);
      const double vv = -(psi({p.x + h, p.y}).vortex - psi({p.x - h, p.y}).vortex) / (2 * h);
      const vec2 s = source_velocity(g, j, p);
      EXPECT_NEAR(us, s.x, 1e-5);
      EXPECT_NEAR(vs, s.y, 1e-5);
      EXPECT_NEAR(uv, s.y, 1e-5);   // vortex velocity (S_y, -S_x)
      EXPECT_NEAR(vv, -s.x, 1e-5);
    }
  }
}

TEST(Influence, TotalStreamFunctionDifferentiatesToTotalVelocity) {
  const auto g = foil();
  const Eigen::VectorXd sigma = Eigen::VectorXd::LinSpaced(g.size(), -1.0, 2.0);  // net source != 0
  const Eigen::VectorXd gamma = Eigen::VectorXd::LinSpaced(g.size(), 0.5, -0.3);
  const double h = 1e-6;
  for (vec2 p : {vec2{-0.5, 0.3}, vec2{0.5, 0.3}, vec2{0.3, -0.2}, vec2{-2.0, -1.0}, vec2{0.5, 2.0}}) {
    auto psi = [&](vec2 q) { return panel_stream_function(g, sigma, gamma, q); };
    const vec2 v = panel_velocity(g, sigma, gamma, p);
    EXPECT_NEAR((psi({p.x, p.y + h}) - psi({p.x, p.y - h})) / (2 * h), v.x, 1e-5);
    EXPECT_NEAR(-(psi({p.x + h, p.y}) - psi({p.x - h, p.y})) / (2 * h), v.y, 1e-5);
  }
}

TEST(Influence, SourceStreamFunctionIsSingleValuedAroundTheBody) {
  // Zero net source: psi returns to its value after a loop around the body.
  const auto g = foil();
  Eigen::VectorXd sigma = Eigen::VectorXd::LinSpaced(g.size(), -1.0, 1.0);
  double q = 0;
  for (int j = 0; j < g.size(); ++j) q += sigma[j] * g.length[j];
  sigma[0] -= q / g.length[0];  // make sum sigma l = 0
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(g.size());
  double prev = panel_stream_function(g, sigma, zero, {0.5 + 0.8, 0.0});
  const double start = prev;
  for (int k = 1; k <= 720; ++k) {
    const double a = 2 * std::numbers::pi * k / 720;
    const double cur = panel_stream_function(g, sigma, zero, {0.5 + 0.8 * std::cos(a), 0.8 * std::sin(a)});
    EXPECT_LT(std::abs(cur - prev), 0.05) << "jump at angle step " << k;
    prev = cur;
  }
  EXPECT_NEAR(prev, start, 1e-9);
}
