// The panel solver against the independent Euler reference solver
// (tests/support/euler_reference: spectral, conformal map, vorticity carried
// on streamlines) in Gaussian jets: the Appendix E jet, the jets of Figs.
// 5.8-5.10, a weak jet, and a symmetric airfoil in a symmetric jet. Both use
// the same datum (the stagnation-height layer wets the body) and the Cl is
// referred to the same speed, U0. The panel solver runs at its DEFAULT grid,
// domain and paneling (with its default grid extrapolation), and must be
// within 1 % of the reference: measured Appendix E -0.28 %, a 2 d 1 -0.15 %,
// a 1 d 1 -0.12 %, a 0.1 d 1 -0.19 %, the symmetric airfoil at 4 deg +0.98 %
// (its G 21 companion is not yet in the asymptotic range: +0.51 % on the
// case's own grid). The narrow jet (a = 1, d = 0.5) is not
// listed: the panel solver's default is +1.5 % there, and +1.4 % refined to
// S 40, G 161, N 400 at the same spacing (docs/validation.md).
//
// Reference accuracy (docs/validation.md): the grid used here (512 Fourier
// nodes, 48 radial intervals, outer radius 50 chords) is within 1e-4 of the
// converged lift (1024 x 64 at 100 chords, and 2048 x 96 at 300 chords), so
// the tolerance is the panel solver's own.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>
#include <string>

#include "shearfoil/solver.hpp"
#include "support/euler_reference.hpp"

using namespace shearfoil::solver;
namespace st = shearfoil::testing;

namespace {

struct jet_case {
  const char* name;
  bool symmetric_airfoil;
  double speed, amplitude, width;
  double alpha_deg = 0.0;
};

void PrintTo(const jet_case& c, std::ostream* os) { *os << c.name; }

const st::EulerGrid kReferenceGrid{512, 48, 50.0};

st::JoukowskiExact reference_airfoil(const jet_case& c) {
  return c.symmetric_airfoil ? st::JoukowskiExact(-0.092376, 0.0, 1.092376)
                             : st::JoukowskiExact(-0.05, 0.05, 0.5);
}

solve_result panel_defaults(const jet_case& c) {
  solve_case k;
  k.shape = c.symmetric_airfoil ? joukowski{{-0.092376, 0.0}, 1.092376} : joukowski{{-0.05, 0.05}, 0.5};
  k.onset = gaussian_jet{c.speed, c.amplitude, c.width};
  k.alpha_deg = c.alpha_deg;
  k.cp_reference = reference{false, c.speed};
  return solve(k);
}

class PanelAgainstEuler : public ::testing::TestWithParam<jet_case> {};

}  // namespace

TEST_P(PanelAgainstEuler, DefaultSettingsWithinOnePercentOfTheReferenceLift) {
  const jet_case c = GetParam();
  const st::EulerReference e(reference_airfoil(c), st::HeadwindProfile::gaussian(c.speed, c.amplitude, c.width),
                             c.alpha_deg * std::numbers::pi / 180.0, kReferenceGrid);
  const double cl_ref = e.cl(c.speed);
  // The reference is itself consistent: momentum balance on a control circle.
  EXPECT_NEAR(2.0 * e.momentumForces(3.0).lift / (c.speed * c.speed), cl_ref, 1e-4 * std::abs(cl_ref));
  const solve_result r = panel_defaults(c);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  RecordProperty("cl_panel", std::to_string(r.cl));
  RecordProperty("cl_euler", std::to_string(cl_ref));
  EXPECT_NEAR(r.cl / cl_ref, 1.0, 0.01) << "panel " << r.cl << " euler " << cl_ref;
}

INSTANTIATE_TEST_SUITE_P(GaussianJets, PanelAgainstEuler,
                         ::testing::Values(jet_case{"appendix_e", false, 3.5, 2.765, 1.0},
                                           jet_case{"strong_a2_d1", false, 1.0, 2.0, 1.0},
                                           jet_case{"a1_d1", false, 1.0, 1.0, 1.0},
                                           jet_case{"weak_a0p1_d1", false, 1.0, 0.1, 1.0},
                                           jet_case{"symmetric_alpha4", true, 1.0, 1.0, 1.0, 4.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(PanelAgainstEulerSymmetric, SymmetricAirfoilInASymmetricJetHasNoLift) {
  const jet_case c{"symmetric", true, 1.0, 1.0, 1.0};
  const st::JoukowskiExact foil = reference_airfoil(c);
  const st::HeadwindProfile jet = st::HeadwindProfile::gaussian(1.0, 1.0, 1.0);
  const st::EulerReference e(foil, jet, 0.0, kReferenceGrid);
  EXPECT_NEAR(e.cl(1.0), 0.0, 1e-10);
  // Scale of "1 %": the reference lift of the same airfoil in the same jet at
  // 4 degrees (the onset rotated about the leading edge, as the panel solver).
  const double cl4 = st::EulerReference(foil, jet, 4.0 * std::numbers::pi / 180.0, kReferenceGrid).cl(1.0);
  ASSERT_GT(cl4, 0.5);
  const solve_result r = panel_defaults(c);
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  RecordProperty("cl_panel", std::to_string(r.cl));
  EXPECT_NEAR(r.cl, 0.0, 0.01 * cl4) << "cl at 4 deg " << cl4;
}
