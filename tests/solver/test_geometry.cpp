// Geometry stage: NACA 4-digit formulas, zero-lift angles, Joukowski mapping,
// user-coordinate re-paneling, panel orientation and control points.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shearfoil/solver/geometry.hpp"
#include "support/joukowski_exact.hpp"

using namespace shearfoil::solver;
constexpr double pi = std::numbers::pi;

TEST(GeometryNaca, ThicknessMatchesPublishedOrdinates) {
  // NACA 0012 half-thickness at x = 0.3 is 0.06002 (Abbott & von Doenhoff).
  naca4 n{0.0, 0.0, 0.12};
  EXPECT_NEAR(naca4_thickness(n, 0.3), 0.06002, 2e-5);
  // Standard coefficient leaves 0.00126 at x = 1; the closed form closes it.
  EXPECT_NEAR(naca4_thickness(n, 1.0), 0.00126, 1e-5);
  n.trailing_edge = naca_trailing_edge::closed_form;
  EXPECT_NEAR(naca4_thickness(n, 1.0), 0.0, 1e-12);
}

TEST(GeometryNaca, ZeroLiftAngleClosedFormMatchesThinAirfoilIntegral) {
  for (double m : {0.02, 0.04, 0.06})
    for (double p : {0.2, 0.4, 0.6}) {
      const naca4 n{m, p, 0.12};
      std::vector<double> x, yc;
      const int k = 4000;
      for (int i = 0; i <= k; ++i) {
        const double xi = 0.5 * (1.0 - std::cos(pi * i / k));
        x.push_back(xi);
        yc.push_back(naca4_camber(n, xi));
      }
      EXPECT_NEAR(naca4_zero_lift_angle(n), thin_airfoil_zero_lift_angle(x, yc), 2e-6) << m << " " << p;
    }
  // NACA 2412: -2.077 degrees (thin-airfoil theory).
  EXPECT_NEAR(naca4_zero_lift_angle({0.02, 0.4, 0.12}) * 180 / pi, -2.077, 2e-3);
}

TEST(GeometryNaca, NodesFollowSeedOrderAndNormalisation) {
  const auto a = make_airfoil(naca4{0.02, 0.4, 0.12}, 50, 50);
  ASSERT_EQ(a.nodes.size(), 101u);
  EXPECT_DOUBLE_EQ(a.nodes.front().x, 1.0);
  EXPECT_DOUBLE_EQ(a.nodes.back().x, 1.0);
  EXPECT_DOUBLE_EQ(a.nodes[50].x, 0.0);
  EXPECT_DOUBLE_EQ(a.nodes[50].y, 0.0);
  for (int i = 1; i < 50; ++i) EXPECT_LT(a.nodes[i].y, a.nodes[100 - i].y) << i;  // lower below upper
}

TEST(GeometryJoukowski, ChordAndZeroLiftMatchExactMapping) {
  const shearfoil::testing::JoukowskiExact ex(-0.05, 0.05, 0.5);
  const auto m = make_joukowski_map(joukowski{{-0.05, 0.05}, 0.5});
  EXPECT_NEAR(m.chord, ex.chordZ(), 1e-9);
  EXPECT_NEAR(m.chord, 1.808421, 1e-6);  // dissertation, Fig. 5.7
  EXPECT_NEAR(m.theta_te * 180 / pi, -5.7392, 1e-4);
  const auto a = make_airfoil(joukowski{{-0.05, 0.05}, 0.5}, 50, 50);
  EXPECT_NEAR(a.zero_lift_angle * 180 / pi, -5.7392, 1e-4);
  EXPECT_NEAR(m.theta_le, ex.thetaLE(), 1e-6);
  for (double t = m.theta_te; t < m.theta_te + 2 * pi; t += 0.05) {
    const auto q = ex.surface(t);
    const vec2 p = m.point(t);
    EXPECT_NEAR(p.x, q.x, 1e-12);
    EXPECT_NEAR(p.y, q.y, 1e-12);
  }
}

TEST(GeometryCoordinates, RepanelledNacaKeepsShapeAndZeroLift) {
  // A NACA 2412 given as 161 Selig-ordered points, re-paneled to 100 panels.
  // The file's frame is kept and the mean line rebuilt normal to itself, so
  // the zero-lift angle is the closed form's (tests/solver/test_coordinates.cpp
  // compares whole solutions).
  const naca4 n{0.02, 0.4, 0.12, naca_trailing_edge::closed_form};
  const auto fine = make_airfoil(n, 80, 80);
  coordinates c;
  for (auto it = fine.nodes.rbegin(); it != fine.nodes.rend(); ++it) c.points.push_back(*it);  // Selig order
  const auto a = make_airfoil(c, 50, 50);
  ASSERT_EQ(a.nodes.size(), 101u);
  EXPECT_NEAR(a.zero_lift_angle * 180 / pi, naca4_zero_lift_angle(n) * 180 / pi, 0.004);
  // A symmetric section has no zero-lift angle.
  const auto sym = make_airfoil(naca4{0.0, 0.0, 0.12, naca_trailing_edge::closed_form}, 80, 80);
  coordinates cs;
  for (auto it = sym.nodes.rbegin(); it != sym.nodes.rend(); ++it) cs.points.push_back(*it);
  EXPECT_NEAR(make_airfoil(cs, 50, 50).zero_lift_angle, 0.0, 1e-7);
  for (const vec2& p : a.nodes) {
    if (p.x < 0.02 || p.x > 0.98) continue;
    const double yu = naca4_camber(n, p.x) + naca4_thickness(n, p.x), yl = naca4_camber(n, p.x) - naca4_thickness(n, p.x);
    EXPECT_LT(std::min(std::abs(p.y - yu), std::abs(p.y - yl)), 2e-3) << p.x;
  }
}

TEST(GeometryCoordinates, RejectsReversedOrderAndDegenerateInput) {
  const auto fine = make_airfoil(naca4{0.0, 0.0, 0.12}, 40, 40);
  coordinates wrong{fine.nodes};  // solver order = reversed Selig
  EXPECT_THROW(make_airfoil(wrong, 50, 50), std::invalid_argument);
  coordinates few{{{1, 0}, {0, 0}, {1, 0}}};
  EXPECT_THROW(make_airfoil(few, 50, 50), std::invalid_argument);
}

TEST(GeometryPanels, NormalsPointOutControlPointsAtMidPanelCollocationAtRcpFromLeadingEdgeEnd) {
  const auto a = make_airfoil(naca4{0.0, 0.0, 0.12}, 19, 29);  // 29 upper / 19 lower
  const auto g = make_panels(a, 0.6);
  ASSERT_EQ(g.size(), 48);
  for (int j = 0; j < g.size(); ++j) {
    const vec2 c = g.control[j], k = g.collocation[j], nrm = g.normal(j);
    EXPECT_FALSE(inside_contour(g.nodes, {c.x + 1e-4 * nrm.x, c.y + 1e-4 * nrm.y})) << j;
    EXPECT_TRUE(inside_contour(g.nodes, {c.x - 1e-4 * nrm.x, c.y - 1e-4 * nrm.y})) << j;
    // control point: mid-panel; collocation point of the vortex system: RCP * l
    // from the leading-edge end of the panel
    EXPECT_NEAR(std::hypot(c.x - g.nodes[j].x, c.y - g.nodes[j].y), 0.5 * g.length[j], 1e-12);
    EXPECT_NEAR(g.cp_offset[j], 0.5 * g.length[j], 1e-15);
    const vec2 le_end = j < g.lower ? g.nodes[j + 1] : g.nodes[j];
    EXPECT_NEAR(std::hypot(k.x - le_end.x, k.y - le_end.y), 0.6 * g.length[j], 1e-12);
    EXPECT_NEAR(std::hypot(k.x - g.nodes[j].x, k.y - g.nodes[j].y), g.collocation_offset[j], 1e-12);
  }
}
