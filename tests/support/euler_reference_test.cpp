// Validation of the independent Euler reference solver (tests/support/
// euler_reference) against the exact conformal-mapping solutions in
// tests/support (uniform flow, linear shear), and its internal consistency in
// a jet: momentum balance on control circles, convergence in grid and outer
// radius, the self-consistent datum, symmetry. Nothing here uses the solver
// library.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "support/euler_reference.hpp"
#include "support/joukowski_exact.hpp"
#include "support/shear_exact.hpp"

namespace {

using shearfoil::testing::EulerDatum;
using shearfoil::testing::EulerGrid;
using shearfoil::testing::EulerReference;
using shearfoil::testing::HeadwindProfile;
using shearfoil::testing::JoukowskiExact;
using shearfoil::testing::LinearShearExact;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

JoukowskiExact symmetric() { return JoukowskiExact(-0.092376, 0.0, 1.092376); }
JoukowskiExact cambered() { return JoukowskiExact(-0.05, 0.05, 0.5); }

// Largest surface-speed difference over 199 circle angles that avoid the
// trailing edge, relative to the free-stream speed U.
template <class Exact>
double maxSpeedError(const EulerReference& e, const Exact& exact_speed, double U) {
  const JoukowskiExact& f = e.foil();
  double err = 0.0;
  for (int i = 1; i < 200; ++i) {
    const double t = f.thetaTE() + 2.0 * kPi * (i + 0.37) / 200.0;
    err = std::max(err, std::abs(e.surfaceSpeed(t) - exact_speed(t)) / U);
  }
  return err;
}

TEST(EulerReferenceUniform, MatchesExactJoukowskiLiftSpeedAndCirculation) {
  for (const JoukowskiExact& foil : {symmetric(), cambered()}) {
    for (double alpha_deg : {-5.0, 0.0, 4.0, 10.0}) {
      const double alpha = alpha_deg * kDeg, U = 2.5;
      const EulerReference e(foil, HeadwindProfile::uniform(U), alpha, {128, 32, 1000});
      SCOPED_TRACE(alpha_deg);
      EXPECT_NEAR(e.cl(U), foil.cl(alpha), 1e-10);
      EXPECT_NEAR(e.drag() / (U * U), 0.0, 1e-10);
      EXPECT_NEAR(e.circulation(), foil.circulation(alpha, U), 1e-10 * U);
      EXPECT_LT(maxSpeedError(e, [&](double t) { return foil.surfaceSpeed(t, alpha, U); }, U),
                1e-10);
      EXPECT_NEAR(e.stagnationTheta(), foil.stagnationTheta(alpha), 1e-10);
      // Momentum balance on control circles at 2 and 50 chords.
      for (double r : {2.0, 50.0}) {
        EXPECT_NEAR(2.0 * e.momentumForces(r).lift / (U * U), foil.cl(alpha), 1e-10) << r;
        EXPECT_NEAR(e.momentumForces(r).drag / (U * U), 0.0, 1e-10) << r;
      }
    }
  }
}

TEST(EulerReferenceLinearShear, MatchesShearExactLiftSpeedAndCirculation) {
  struct shear_case {
    JoukowskiExact foil;
    double alpha_deg, K;
  };
  for (const shear_case& c : {shear_case{symmetric(), 0.0, 0.2}, shear_case{symmetric(), 5.0, -0.2},
                              shear_case{symmetric(), 10.0, 0.3},
                              shear_case{cambered(), 4.0, -0.15}, shear_case{cambered(), -5.0, 0.5}}) {
    const double alpha = c.alpha_deg * kDeg, U0 = 1.0;
    const EulerReference e(c.foil, HeadwindProfile::linear(U0, c.K), alpha, {128, 32, 1000});
    const LinearShearExact exact(c.foil, U0, c.K, alpha);
    SCOPED_TRACE(testing::Message() << "alpha " << c.alpha_deg << " K " << c.K);
    const double cl_exact = exact.pressureForces(U0, U0).cl;
    EXPECT_NEAR(e.cl(U0), cl_exact, 1e-10);
    EXPECT_NEAR(e.circulation(), exact.circulation(), 1e-10);
    EXPECT_LT(maxSpeedError(e, [&](double t) { return exact.surfaceSpeed(t); }, U0), 1e-10);
    EXPECT_NEAR(e.stagnationTheta(), exact.stagnationTheta(), 1e-10);
    // The shear increment, the quantity the panel solver is judged on.
    const EulerReference e0(c.foil, HeadwindProfile::uniform(U0), alpha, {128, 32, 1000});
    EXPECT_NEAR(e.cl(U0) - e0.cl(U0), cl_exact - c.foil.cl(alpha),
                1e-8 * std::abs(cl_exact - c.foil.cl(alpha)));
    for (double r : {2.0, 50.0}) EXPECT_NEAR(2.0 * e.momentumForces(r).lift, cl_exact, 1e-10) << r;
  }
}

// A jet: the lift from the surface integral of q^2/2 and from the momentum
// balance on control circles agree (the field satisfies Euler's equations, not
// just the boundary conditions); the lift is converged in angular and radial
// resolution and outer radius; the datum is self-consistent.
TEST(EulerReferenceJet, MomentumBalanceAndConvergenceInGridAndOuterRadius) {
  const HeadwindProfile jet = HeadwindProfile::gaussian(1.0, 2.0, 1.0);
  const EulerReference coarse(cambered(), jet, 0.0, {512, 48, 50.0});
  const EulerReference fine(cambered(), jet, 0.0, {1024, 64, 100.0});
  const double cl = fine.cl(1.0);
  ASSERT_GT(cl, 5.0);
  for (double r : {1.5, 3.0, 20.0}) {
    EXPECT_NEAR(2.0 * fine.momentumForces(r).lift, cl, 1e-5 * cl) << r;
    EXPECT_NEAR(fine.momentumForces(r).drag, fine.drag(), 1e-5 * cl) << r;
  }
  EXPECT_NEAR(fine.drag(), 0.0, 1e-5 * cl);  // d'Alembert holds in a parallel shear flow
  EXPECT_NEAR(coarse.cl(1.0), cl, 1e-4 * cl);
  // Stagnation-height datum: y_s is the wind-frame height of the front
  // stagnation point of the solution itself.
  const std::complex<double> stag = fine.foil().mapNormalised(fine.foil().zeta(fine.stagnationTheta()));
  EXPECT_NEAR(fine.yS(), stag.imag(), 1e-10);
  EXPECT_LT(std::abs(fine.yS()), 0.01);
  // A given datum is honoured, and a lower dividing streamline (more of the
  // fast core passing over the airfoil) carries more lift.
  const EulerReference low(cambered(), jet, 0.0, {512, 48, 50.0}, EulerDatum{false, -0.1});
  EXPECT_EQ(low.yS(), -0.1);
  EXPECT_GT(low.cl(1.0), coarse.cl(1.0) * 1.02);
}

TEST(EulerReferenceJet, SymmetricAirfoilInASymmetricJetIsAntisymmetricInAlpha) {
  const HeadwindProfile jet = HeadwindProfile::gaussian(1.0, 1.0, 1.0);
  const EulerReference zero(symmetric(), jet, 0.0, {256, 48, 50.0});
  EXPECT_NEAR(zero.cl(1.0), 0.0, 1e-12);
  EXPECT_NEAR(zero.yS(), 0.0, 1e-12);
  // The onset is rotated about the normalised origin, which for the symmetric
  // airfoil lies on its axis: Cl(-alpha) = -Cl(alpha), y_s(-alpha) = -y_s(alpha).
  const EulerReference up(symmetric(), jet, 4.0 * kDeg, {256, 48, 50.0});
  const EulerReference down(symmetric(), jet, -4.0 * kDeg, {256, 48, 50.0});
  EXPECT_GT(up.cl(1.0), 1.0);
  EXPECT_NEAR(up.cl(1.0), -down.cl(1.0), 1e-10);
  EXPECT_NEAR(up.yS(), -down.yS(), 1e-10);
}

}  // namespace
