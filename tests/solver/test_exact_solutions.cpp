// Validation against exact solutions by conformal mapping (tests/support):
// Joukowski and Karman-Trefftz airfoils in uniform flow and in linear shear (constant vorticity,
// so the perturbation is irrotational and the mapping solves it exactly).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <numbers>

#include "shearfoil/solver.hpp"
#include "support/joukowski_exact.hpp"
#include "support/karman_trefftz_exact.hpp"
#include "support/shear_exact.hpp"

using namespace shearfoil::solver;
namespace ex = shearfoil::testing;
constexpr double deg = std::numbers::pi / 180.0;

namespace {
struct setup {
  double xz, yz, a, alpha_deg;
};
const setup symmetric10{-0.092376, 0.0, 1.092376, 10.0};
const setup cambered4{-0.05, 0.05, 0.5, 4.0};

solve_result run(const setup& s, int panels, headwind onset = uniform_flow{1.0}) {
  solve_case c;
  c.shape = joukowski{{s.xz, s.yz}, s.a};
  c.panels.lower = c.panels.upper = panels / 2;
  c.alpha_deg = s.alpha_deg;
  c.onset = onset;
  return solve(c);
}

// Largest |Cp - Cp_exact| over control points with x_min <= x <= 0.95.
template <class Exact>
double cp_error(const solve_result& r, Exact exact_cp, double x_min = 0.05) {
  double worst = 0.0;
  for (std::size_t i = 0; i < r.x.size(); ++i) {
    if (r.x[i] < x_min || r.x[i] > 0.95) continue;
    worst = std::max(worst, std::abs(r.cp[i] - exact_cp(ex::Vec2{r.x[i], r.y[i]})));
  }
  return worst;
}
}  // namespace

class UniformJoukowski : public ::testing::TestWithParam<setup> {};

TEST_P(UniformJoukowski, LiftWithinHalfPercentAndCpWithinTwoHundredthsAt100Panels) {
  const setup s = GetParam();
  const ex::JoukowskiExact foil(s.xz, s.yz, s.a);
  const solve_result r = run(s, 100);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_NEAR(r.cl / foil.cl(s.alpha_deg * deg), 1.0, 0.005);
  auto exact = [&](ex::Vec2 p) { return foil.cpNearest(p, s.alpha_deg * deg); };
  // Within 0.02 from x = 0.1 on; between 0.05 and 0.1, on the suction peak of
  // the symmetric section at 10 deg (Cp = -2.7, dCp/dx = 17), the seed's
  // RCP = 0.6 gives 0.021 at x = 0.0625 (0.012 with RCP = 0.55): allow 0.025.
  EXPECT_LT(cp_error(r, exact, 0.1), 0.02);
  EXPECT_LT(cp_error(r, exact, 0.05), 0.025);
  EXPECT_NEAR(r.zero_lift_angle_deg, foil.zeroLiftAlpha() / deg, 1e-6);
  EXPECT_LT(std::abs(r.cd), 0.01);
  // Moments about the leading edge and quarter chord (the origin and (0.25, 0);
  // the exact leading edge of the cambered section is 0.002 c above the origin).
  EXPECT_NEAR(r.cm_le, foil.cmAbout(s.alpha_deg * deg, {0.0, 0.0}), 0.01);
  EXPECT_NEAR(r.cm_c4, foil.cmAbout(s.alpha_deg * deg, {0.25, 0.0}), 0.01);
}

TEST_P(UniformJoukowski, ErrorFallsAsPanelsAreRefined) {
  const setup s = GetParam();
  const ex::JoukowskiExact foil(s.xz, s.yz, s.a);
  double prev_cl = INFINITY, prev_cp = INFINITY;
  for (int n : {20, 50, 100, 200, 400}) {
    const solve_result r = run(s, n);
    ASSERT_EQ(r.status, solve_status::ok) << n;
    const double e_cl = std::abs(r.cl - foil.cl(s.alpha_deg * deg));
    const double e_cp = cp_error(r, [&](ex::Vec2 p) { return foil.cpNearest(p, s.alpha_deg * deg); });
    // Cl errors of the cambered section are below 0.1% from 50 panels on and
    // change sign; require them to stay there, and the Cp error to fall.
    if (n >= 100) {
      EXPECT_LT(e_cl, std::max(prev_cl, 0.001 * foil.cl(s.alpha_deg * deg))) << n;
    }
    EXPECT_LT(e_cp, prev_cp) << n;
    prev_cl = e_cl;
    prev_cp = e_cp;
  }
  EXPECT_LT(prev_cl / foil.cl(s.alpha_deg * deg), 0.002);  // 400 panels
}

INSTANTIATE_TEST_SUITE_P(Seed, UniformJoukowski, ::testing::Values(symmetric10, cambered4),
                         [](const auto& info) { return info.param.yz == 0.0 ? "Symmetric10deg" : "Cambered4deg"; });

// The lift that linear shear adds, Cl(K) - Cl(0) with U = U0 + K n and Cl on
// U0, against the exact conformal-mapping solutions: cusped (Joukowski,
// symmetric and cambered) and finite-angle (Karman-Trefftz, tau = 18 deg,
// given to the solver as coordinates) trailing edges, alpha -5, 0, 5, 10 deg,
// K = -0.5, +0.3, +0.5. Every case must converge (the error falls with each
// doubling of the panels and by at least 2.4x from 100 to 400 panels), and be
// within 0.5 % of the increment wherever the measured convergence reaches it
// (`within_half_percent_from`: the first of 100, 200, 400 panels where it
// does; 0 = not even at 400: the cambered section at 5 and 10 deg, 0.57 % and
// 0.88 % at 400 panels). The measured table is in docs/validation.md.
enum class shear_foil { symmetric_joukowski, cambered_joukowski, karman_trefftz };
struct shear_setup {
  shear_foil foil;
  double alpha_deg, k;
  int within_half_percent_from;
  const char* name;
};

airfoil shear_airfoil(shear_foil f) {
  switch (f) {
    case shear_foil::symmetric_joukowski: return joukowski{{-0.092376, 0.0}, 1.092376};
    case shear_foil::cambered_joukowski: return joukowski{{-0.05, 0.05}, 0.5};
    case shear_foil::karman_trefftz: {
      coordinates c;
      for (const ex::Vec2 p : ex::KarmanTrefftzExact(-0.092376, 0.0, 1.092376, 1.9).seligPoints(400))
        c.points.push_back({p.x, p.y});
      return c;
    }
  }
  return {};
}

double exact_increment(const shear_setup& s) {
  const double a = s.alpha_deg * deg;
  if (s.foil == shear_foil::karman_trefftz) {
    const ex::KarmanTrefftzExact f(-0.092376, 0.0, 1.092376, 1.9);
    return ex::KarmanTrefftzShearExact(f, 1.0, s.k, a).pressureForces(1.0, 1.0).cl - f.cl(a);
  }
  const ex::JoukowskiExact f = s.foil == shear_foil::symmetric_joukowski ? ex::JoukowskiExact(-0.092376, 0.0, 1.092376)
                                                                          : ex::JoukowskiExact(-0.05, 0.05, 0.5);
  return ex::LinearShearExact(f, 1.0, s.k, a).pressureForces(1.0, 1.0).cl - f.cl(a);
}

class LinearShearIncrement : public ::testing::TestWithParam<shear_setup> {};

TEST_P(LinearShearIncrement, LiftAddedByShearMatchesTheExactSolution) {
  const shear_setup s = GetParam();
  const double exact = exact_increment(s);
  double prev = INFINITY, first = 0.0;
  for (int panels : {100, 200, 400}) {
    solve_case c;
    c.shape = shear_airfoil(s.foil);
    c.panels.lower = c.panels.upper = panels / 2;
    c.alpha_deg = s.alpha_deg;
    c.cp_reference = reference{false, 1.0};  // lift referred to U0 (the head cancels)
    const solve_result r0 = solve(c);
    c.onset = linear_shear{1.0, s.k};
    const solve_result r = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    ASSERT_EQ(r0.status, solve_status::ok) << r0.message;
    EXPECT_EQ(r.iterations, 1);  // constant vorticity: no iteration
    const double e = std::abs((r.cl - r0.cl) / exact - 1.0);
    RecordProperty("error_" + std::to_string(panels), std::to_string(e));
    if (s.within_half_percent_from != 0 && panels >= s.within_half_percent_from) {
      EXPECT_LT(e, 0.005) << panels << " panels, exact increment " << exact;
    }
    EXPECT_LT(e, prev) << panels << " panels: not converging";
    if (panels == 100) first = e;
    prev = e;
  }
  EXPECT_LT(prev, first / 2.4) << "100 -> 400 panels";  // measured: at least 2.49x
}

INSTANTIATE_TEST_SUITE_P(
    Exact, LinearShearIncrement,
    ::testing::Values(
        shear_setup{shear_foil::symmetric_joukowski, -5.0, 0.5, 200, "SymmetricMinus5degK05"},
        shear_setup{shear_foil::symmetric_joukowski, 0.0, -0.5, 200, "Symmetric0degKm05"},
        shear_setup{shear_foil::symmetric_joukowski, 0.0, 0.3, 200, "Symmetric0degK03"},
        shear_setup{shear_foil::symmetric_joukowski, 5.0, -0.5, 200, "Symmetric5degKm05"},
        shear_setup{shear_foil::symmetric_joukowski, 5.0, 0.3, 200, "Symmetric5degK03"},
        shear_setup{shear_foil::symmetric_joukowski, 10.0, -0.5, 200, "Symmetric10degKm05"},
        shear_setup{shear_foil::symmetric_joukowski, 10.0, 0.3, 200, "Symmetric10degK03"},
        shear_setup{shear_foil::symmetric_joukowski, 10.0, 0.5, 200, "Symmetric10degK05"},
        shear_setup{shear_foil::cambered_joukowski, -5.0, -0.5, 100, "CamberedMinus5degKm05"},
        shear_setup{shear_foil::cambered_joukowski, -5.0, 0.5, 100, "CamberedMinus5degK05"},
        shear_setup{shear_foil::cambered_joukowski, 0.0, 0.5, 200, "Cambered0degK05"},
        shear_setup{shear_foil::cambered_joukowski, 0.0, -0.5, 200, "Cambered0degKm05"},
        shear_setup{shear_foil::cambered_joukowski, 5.0, 0.3, 0, "Cambered5degK03"},
        shear_setup{shear_foil::cambered_joukowski, 5.0, -0.5, 0, "Cambered5degKm05"},
        shear_setup{shear_foil::cambered_joukowski, 10.0, 0.3, 0, "Cambered10degK03"},
        shear_setup{shear_foil::cambered_joukowski, 10.0, -0.5, 0, "Cambered10degKm05"},
        shear_setup{shear_foil::karman_trefftz, -5.0, 0.5, 200, "KarmanTrefftz18degMinus5degK05"},
        shear_setup{shear_foil::karman_trefftz, 0.0, 0.3, 200, "KarmanTrefftz18deg0degK03"},
        shear_setup{shear_foil::karman_trefftz, 0.0, -0.5, 200, "KarmanTrefftz18deg0degKm05"},
        shear_setup{shear_foil::karman_trefftz, 5.0, -0.5, 200, "KarmanTrefftz18deg5degKm05"},
        shear_setup{shear_foil::karman_trefftz, 10.0, 0.3, 100, "KarmanTrefftz18deg10degK03"},
        shear_setup{shear_foil::karman_trefftz, 10.0, -0.5, 100, "KarmanTrefftz18deg10degKm05"}),
    [](const auto& info) { return info.param.name; });

// Surface Cp in linear shear against the exact solution (Cp on U0, total head
// of the body streamline).
TEST(LinearShearJoukowskiCp, WithinThreeHundredthsAt100Panels) {
  const ex::JoukowskiExact foil(-0.05, 0.05, 0.5);
  const ex::LinearShearExact exact(foil, 5.26, 1.0, 4.0 * deg);
  solve_case c;
  c.shape = joukowski{{-0.05, 0.05}, 0.5};
  c.alpha_deg = 4.0;
  c.onset = linear_shear{5.26, 1.0};
  c.cp_reference = reference{false, 5.26};
  const solve_result r = solve(c);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_LT(cp_error(r, [&](ex::Vec2 p) { return exact.cpNearest(p, r.u_upstream, 5.26); }), 0.03);
}
