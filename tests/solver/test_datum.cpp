// The datum of the rotational iteration (upstream_datum, case.hpp): the held
// vorticity omega_up(Y(psi)) against the onset itself, the stated datum as a
// fixed point of the default one, independence of the square for a weak jet,
// second-order grid convergence, the stated uncertainty, the inflow-edge
// transport the dissertation used, and bad datum values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>
#include <string>

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/rotational.hpp"

using namespace shearfoil::solver;

namespace {
solve_case jet(double speed, double amplitude, double width, double size = 10.0, int grid = 41, int panels = 100) {
  solve_case c;
  c.shape = joukowski{{-0.05, 0.05}, 0.5};
  c.onset = gaussian_jet{speed, amplitude, width};
  c.grid_domain = {size, grid, {0.0, 0.0}};
  c.panels.lower = c.panels.upper = panels / 2;
  return c;
}
solve_case appendix_e() { return jet(3.5, 2.765, 1.0); }
}  // namespace

TEST(HeldDatum, TheUndisturbedJetCarriesNoPerturbationVorticity) {
  // psi equal to the onset's, the body layer at n = 0: every node away from
  // the contour is on its own layer, so omega_up(Y) - omega_up(n) = 0 up to
  // Newton's tolerance, at any angle of attack.
  const auto g = make_panels(make_airfoil(naca4{0.0, 0.0, 0.12}, 20, 20), 0.6);
  for (double alpha_deg : {0.0, 7.0}) {
    const onset_field on(gaussian_jet{2.0, 1.5, 0.7}, std::nullopt, alpha_deg * std::numbers::pi / 180, 10.0);
    const vorticity_grid grid(domain{}, g, on);
    const auto zp = grid.held_vorticity(grid.onset_psi(), 0.0, 0.0);
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < zp.size(); ++k) {
      scale = std::max(scale, std::abs(on.vorticity(grid.nodes()[k])));
      if (grid.outside_fraction()[k] == 1.0 && !grid.blocked()[k]) worst = std::max(worst, std::abs(zp[k]));
    }
    EXPECT_LT(worst, 1e-10 * scale) << alpha_deg;
  }
}

TEST(HeldDatum, AShiftedStreamFunctionMapsEveryNodeToTheLayerOfEqualFlux) {
  // psi + shift: node k carries omega_up(Y), psi_up(Y) = psi_up(n_k) + shift,
  // Y checked by bisection here.
  const auto g = make_panels(make_airfoil(naca4{0.0, 0.0, 0.12}, 20, 20), 0.6);
  const onset_field on(gaussian_jet{1.0, 3.0, 0.5}, std::nullopt, 0.0, 10.0);
  const vorticity_grid grid(domain{}, g, on);
  const double shift = 0.8;
  const auto zp = grid.held_vorticity(grid.onset_psi(), shift, 0.0);
  for (std::size_t k = 0; k < zp.size(); k += 7) {
    if (grid.outside_fraction()[k] != 1.0 || grid.blocked()[k]) continue;
    const double n = grid.nodes()[k].y, target = on.upstream_stream(n) + shift;
    double lo = n - 1.0, hi = n + 1.0;
    for (int it = 0; it < 200; ++it) (on.upstream_stream(0.5 * (lo + hi)) < target ? lo : hi) = 0.5 * (lo + hi);
    const double expect = on.upstream_vorticity(0.5 * (lo + hi)) - on.upstream_vorticity(n);
    EXPECT_NEAR(zp[k], expect, 1e-9 * (1.0 + std::abs(expect))) << k;
  }
}

TEST(Datum, InflowEdgeReproducesTheDissertationsTransport) {
  // The transport from the square's inflow edge is the seed's (and the only
  // one before the datum existed): Appendix E at the seed's settings gives
  // 2L = Cl U(y_inf)^2 = 101.9661 with that transport (101.8236 before the
  // surface speed moved to the panel midpoints and the Kutta condition to the
  // trailing edge; 102.2283 with the Kutta-compatible onset split alone,
  // 102.2935 before it; the equal trailing-edge steps of the cambered
  // Joukowski paneling moved it between those).
  solve_case c = appendix_e();
  c.datum.kind = datum_kind::inflow_edge;
  const solve_result r = solve(c);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_EQ(r.datum_used, datum_kind::inflow_edge);
  EXPECT_NEAR(r.cl * r.reference_speed * r.reference_speed / 101.9661, 1.0, 2e-6);
}

TEST(Datum, DefaultHoldsTheStagnationPointsOwnLayer) {
  const solve_result r = solve(appendix_e());
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_EQ(r.datum_used, datum_kind::stagnation_height);
  // The Cp reference is the held layer's speed.
  EXPECT_NEAR(r.u_upstream, 3.5 * (1 + 2.765 * std::exp(-r.datum_height * r.datum_height)), 1e-12);
  // Stating that height reproduces the default: the default is the fixed
  // point of the stated datum (to the iteration tolerance).
  solve_case c = appendix_e();
  c.datum = {datum_kind::height, r.datum_height};
  const solve_result s = solve(c);
  ASSERT_EQ(s.status, solve_status::ok) << s.message;
  EXPECT_EQ(s.datum_used, datum_kind::height);
  EXPECT_NEAR(s.cl / r.cl, 1.0, 2e-4);
  // Another layer is another flow: a body 0.3 chord below the jet's axis.
  c.datum = {datum_kind::height, -0.3};
  const solve_result low = solve(c);
  ASSERT_EQ(low.status, solve_status::ok) << low.message;
  EXPECT_NEAR(low.u_upstream, 3.5 * (1 + 2.765 * std::exp(-0.09)), 1e-12);
  EXPECT_GT(std::abs(low.cl * low.u_upstream * low.u_upstream / (r.cl * r.u_upstream * r.u_upstream) - 1.0), 0.02);
}

TEST(Datum, AWeakJetDoesNotDependOnTheSquare) {
  // a = 0.1: the square's size (S 10 -> 20 at the same spacing) moves Cl by
  // 4.5e-4 relative; under the inflow-edge datum by 1.1e-3.
  const solve_result a = solve(jet(1.0, 0.1, 1.0, 10.0, 41));
  const solve_result b = solve(jet(1.0, 0.1, 1.0, 20.0, 81));
  ASSERT_EQ(a.status, solve_status::ok);
  ASSERT_EQ(b.status, solve_status::ok);
  EXPECT_NEAR(a.cl / b.cl, 1.0, 7e-4);
}

TEST(Datum, GridConvergesAtSecondOrder) {
  // A 0.5-chord jet, S = 10, G = 41, 81, 161 (h = 0.25, 0.125, 0.0625), each
  // on its own grid (no extrapolation): successive differences 0.0630 and
  // 0.0154 (ratio 4.1). This is what the default extrapolation relies on.
  double cl[3];
  const int grids[3] = {41, 81, 161};
  for (int k = 0; k < 3; ++k) {
    solve_case c = jet(1.0, 1.0, 0.5, 10.0, grids[k]);
    c.estimate_uncertainty = false;
    c.extrapolate_grid = false;
    const solve_result r = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    EXPECT_FALSE(r.cl_unextrapolated.has_value());
    cl[k] = r.cl;
  }
  const double ratio = (cl[0] - cl[1]) / (cl[1] - cl[2]);
  EXPECT_GT(ratio, 3.4) << cl[0] << " " << cl[1] << " " << cl[2];
  EXPECT_LT(ratio, 4.8);
}

TEST(Datum, TheSquareDoesNotMoveTheLiftAtFixedSpacing) {
  // The 0.5-chord jet at h = 0.25 on S = 10, 20, 40 (G 41, 81, 161), each on
  // its own grid: 2.22899, 2.23011, 2.23164 (with main's panel system of
  // 9e8cb31; 2.22802, 2.23145, 2.23146 before it). Before the panels' net source was
  // closed (close_source_flux in solve.cpp) this fell 1.6 % per doubling of S:
  // the stream function's branch cut put other layers' vorticity on every node
  // across it, along the whole wake.
  double cl[3];
  const double sizes[3] = {10.0, 20.0, 40.0};
  const int grids[3] = {41, 81, 161};
  for (int k = 0; k < 3; ++k) {
    solve_case c = jet(1.0, 1.0, 0.5, sizes[k], grids[k]);
    c.estimate_uncertainty = false;
    c.extrapolate_grid = false;
    const solve_result r = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    cl[k] = r.cl;
  }
  EXPECT_NEAR(cl[1] / cl[0], 1.0, 1e-3) << cl[0] << " " << cl[1];
  EXPECT_NEAR(cl[2] / cl[1], 1.0, 1e-3) << cl[1] << " " << cl[2];
}

namespace {
struct refinement_case {
  const char* name;
  double speed, amplitude, width;
};
void PrintTo(const refinement_case& c, std::ostream* os) { *os << c.name; }
class ConvergedByDefault : public ::testing::TestWithParam<refinement_case> {};
}  // namespace

TEST_P(ConvergedByDefault, DefaultsWithinHalfAPercentOfTheRefinedStudy) {
  // Defaults (S 10, G 41, N 100) against the same case refined in grid, domain
  // and panels (S 40, G 161, N 400), both as a user gets them (extrapolated).
  // Measured: Appendix E -0.33 %, a 2 d 1 +0.15 %, a 1 d 1 +0.03 %,
  // a 1 d 0.5 +0.10 %, a 0.1 d 1 -0.19 %. (Not met: a 3 d 0.5, whose refined
  // iteration does not converge in 100 passes; docs/validation.md.)
  const refinement_case p = GetParam();
  solve_case d = jet(p.speed, p.amplitude, p.width);
  d.estimate_uncertainty = false;
  solve_case f = jet(p.speed, p.amplitude, p.width, 40.0, 161, 400);
  f.estimate_uncertainty = false;
  const solve_result rd = solve(d), rf = solve(f);
  ASSERT_EQ(rd.status, solve_status::ok) << rd.message;
  ASSERT_EQ(rf.status, solve_status::ok) << rf.message;
  ASSERT_TRUE(rd.cl_unextrapolated.has_value());
  ASSERT_TRUE(rf.cl_unextrapolated.has_value());
  RecordProperty("cl_default", std::to_string(rd.cl));
  RecordProperty("cl_refined", std::to_string(rf.cl));
  EXPECT_NEAR(rd.cl / rf.cl, 1.0, 5e-3) << "default " << rd.cl << " refined " << rf.cl;
}

INSTANTIATE_TEST_SUITE_P(Jets, ConvergedByDefault,
                         ::testing::Values(refinement_case{"appendix_e", 3.5, 2.765, 1.0},
                                           refinement_case{"a2_d1", 1.0, 2.0, 1.0},
                                           refinement_case{"a1_d1", 1.0, 1.0, 1.0},
                                           refinement_case{"a1_d0p5", 1.0, 1.0, 0.5},
                                           refinement_case{"a0p1_d1", 1.0, 0.1, 1.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Datum, StatesItsNumericalUncertainty) {
  const solve_result r = solve(jet(1.0, 1.0, 0.5));
  ASSERT_EQ(r.status, solve_status::ok);
  ASSERT_TRUE(r.cl_uncertainty.has_value());
  // The finer solve (G 81, N 200, same square) lies within it.
  solve_case fine = jet(1.0, 1.0, 0.5, 10.0, 81, 200);
  fine.estimate_uncertainty = false;
  const solve_result f = solve(fine);
  ASSERT_EQ(f.status, solve_status::ok);
  EXPECT_LE(std::abs(f.cl - r.cl), *r.cl_uncertainty);
  EXPECT_GT(*r.cl_uncertainty, 0.0);
  // Irrotational onsets need no iteration and state none.
  solve_case u = jet(1.0, 0.0, 1.0);
  EXPECT_FALSE(solve(u).cl_uncertainty.has_value());
}

TEST(Datum, DraftsAreTransportedFromTheInflowEdge) {
  solve_case c;
  c.shape = joukowski{{-0.05, 0.05}, 0.5};
  c.onset = uniform_flow{6.0};
  c.vertical_draft = draft{draft_shape::cosine, 2.3213, 0.0, 0.0, 1.0, true};
  const solve_result r = solve(c);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_EQ(r.datum_used, datum_kind::inflow_edge);
}

TEST(Datum, BadValuesNameTheField) {
  solve_case c = appendix_e();
  c.datum = {datum_kind::height, std::nan("")};
  EXPECT_EQ(validate(c).rfind("datum.height:", 0), 0u) << validate(c);
  c.datum.height = 150.0;
  EXPECT_EQ(validate(c).rfind("datum.height:", 0), 0u) << validate(c);
  c.datum.height = 0.1;
  EXPECT_EQ(validate(c), "");
  c.vertical_draft = draft{};
  EXPECT_EQ(validate(c).rfind("datum.height:", 0), 0u) << validate(c);
  EXPECT_EQ(solve(c).status, solve_status::bad_input);
}
