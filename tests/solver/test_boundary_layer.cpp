// Boundary-layer stage against exact and classical results that do not depend
// on the panel method: the flat plate (Blasius' laminar skin friction and
// momentum thickness, the 1/7-power-law turbulent skin friction), the
// stagnation-point (Hiemenz) similarity solution, Howarth's linearly retarded
// flow (laminar separation), and the e^N envelope integrated in closed form on
// the flat plate.
#include <gtest/gtest.h>

#include <cmath>

#include "shearfoil/solver/boundary_layer.hpp"

namespace {

using namespace shearfoil::solver;

// Stations geometrically clustered toward s = 0 (as panels are near a leading
// edge), from s0 to length.
boundary_layer_input stations(double s0, double length, int m, double (*ue)(double)) {
  boundary_layer_input in;
  for (int k = 0; k < m; ++k) {
    const double s = s0 * std::pow(length / s0, double(k) / (m - 1));
    in.s.push_back(s);
    in.ue.push_back(ue(s));
    in.x.push_back(s);
  }
  return in;
}

double flat(double) { return 1.0; }

TEST(flat_plate, laminar_skin_friction_and_momentum_thickness_are_blasius) {
  const double re = 1e6;
  const boundary_layer_side b = march_boundary_layer(stations(1e-4, 1.0, 200, flat), re, 15.0);
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_FALSE(b.transition_x);  // Re_x = 1e6 is below transition with ncrit 15
  double worst_cf = 0.0, worst_theta = 0.0;
  for (std::size_t k = 0; k < b.s.size(); ++k) {
    const double rex = re * b.s[k];
    worst_cf = std::max(worst_cf, std::abs(b.cf[k] * std::sqrt(rex) / 0.664 - 1.0));
    worst_theta = std::max(worst_theta, std::abs(b.theta[k] * std::sqrt(rex) / b.s[k] / 0.664 - 1.0));
    EXPECT_NEAR(b.h[k], 2.591, 0.03) << "x " << b.s[k];
  }
  EXPECT_LT(worst_cf, 0.005);     // measured 0.28 %
  EXPECT_LT(worst_theta, 0.005);  // measured 0.32 %
  // Friction drag of one side of the plate: 1.328 / sqrt(Re).
  EXPECT_NEAR(b.cd_friction * std::sqrt(re) / 1.328, 1.0, 0.005);
}

TEST(flat_plate, turbulent_skin_friction_is_the_seventh_power_law) {
  const double re = 1e7;
  boundary_layer_input in = stations(1e-5, 1.0, 300, flat);
  in.trip_s = 1e-5;  // turbulent from the leading edge
  const boundary_layer_side b = march_boundary_layer(in, re, 9.0);
  ASSERT_TRUE(b.ok) << b.message;
  ASSERT_TRUE(b.transition_forced);
  double worst = 0.0;
  for (std::size_t k = 0; k < b.s.size(); ++k) {
    const double rex = re * b.s[k];
    if (rex < 5e5) continue;  // the law holds for 5e5 < Re_x < 1e7
    worst = std::max(worst, std::abs(b.cf[k] / (0.0576 * std::pow(rex, -0.2)) - 1.0));
  }
  EXPECT_LT(worst, 0.07);  // measured 6.4 % (Head + Ludwieg-Tillmann vs the power law)
  EXPECT_FALSE(b.separation_x);
}

TEST(flat_plate, free_transition_where_the_envelope_reaches_ncrit) {
  // On the flat plate H is constant, so dN/dRe_theta is too and
  // N = (dN/dRe_theta)(Re_theta - Re_theta,crit) past the onset ramp: the
  // transition Re_theta follows in closed form from the same envelope.
  const double re = 1e7, ncrit = 9.0;
  const boundary_layer_side b = march_boundary_layer(stations(1e-5, 1.0, 400, flat), re, ncrit);
  ASSERT_TRUE(b.ok) << b.message;
  ASSERT_TRUE(b.transition_s);
  EXPECT_FALSE(b.transition_forced);
  const double h = b.h[b.h.size() / 4];
  // dN/dxi = dN/dRe_theta * dRe_theta/dxi with dRe_theta/dxi = Re Cf/2 on the
  // plate; amplification_rate gives dN/dxi.
  const double theta = 1e-4, rt = 2000.0;
  const double dn_dret = amplification_rate(h, theta, rt) * theta / (0.5 * laminar_cf_ret(h));
  const double hmi = 1.0 / (h - 1.0);
  const double log_crit = 2.492 * std::pow(hmi, 0.43) + 0.7 * (std::tanh(14.0 * hmi - 9.24) + 1.0);
  // The cubic onset ramp over log10 Re_theta in [crit - 0.08, crit + 0.08]
  // contributes half its width in Re_theta terms to first order.
  const double ret_lo = std::pow(10.0, log_crit - 0.08), ret_hi = std::pow(10.0, log_crit + 0.08);
  const double ret_tr = ret_hi + ncrit / dn_dret - 0.5 * (ret_hi - ret_lo);
  const double ret_at = 0.664 * std::sqrt(re * *b.transition_s) * 1.0032;  // the march's theta (0.32 % above Blasius)
  EXPECT_NEAR(ret_at / ret_tr, 1.0, 0.02);
}

double stagnation(double s) { return 2.0 * s; }

TEST(falkner_skan, stagnation_point_is_hiemenz) {
  // Ue = k s: theta = 0.2923 sqrt(nu/k), H = 2.216 (Hiemenz flow).
  const double re = 1e6, k = 2.0;
  const boundary_layer_side b = march_boundary_layer(stations(1e-4, 0.05, 100, stagnation), re, 15.0);
  ASSERT_TRUE(b.ok) << b.message;
  const double exact = 0.2923 * std::sqrt(1.0 / (re * k));
  for (std::size_t i = 0; i < b.s.size(); ++i) {
    EXPECT_NEAR(b.theta[i] / exact, 1.0, 0.005) << "s " << b.s[i];  // measured 0.34 %
    EXPECT_NEAR(b.h[i] / 2.216, 1.0, 0.007) << "s " << b.s[i];       // measured 0.6 %
  }
}

double howarth(double s) { return 1.0 - s / 8.0; }

TEST(howarth, linearly_retarded_flow_separates_near_the_exact_point) {
  // Ue = U (1 - x/8L): the exact (series) solution separates at x = 0.959 L,
  // independent of the Reynolds number.
  for (double re : {1e5, 1e6}) {
    const boundary_layer_side b = march_boundary_layer(stations(1e-4, 1.5, 300, howarth), re, 15.0);
    ASSERT_TRUE(b.ok) << b.message;
    ASSERT_TRUE(b.laminar_separation_x);
    EXPECT_NEAR(*b.laminar_separation_x, 0.959, 0.03) << "Re " << re;  // measured 0.987
    // Without transition the separation stands; with it (a bubble) it does not.
    EXPECT_EQ(b.separation_x.has_value(), !b.transition_x.has_value()) << "Re " << re;
  }
}

TEST(boundary_layer, bad_input_is_a_message_not_a_nan) {
  boundary_layer_input in = stations(1e-4, 1.0, 20, flat);
  in.ue[7] = -0.1;
  boundary_layer_side b = march_boundary_layer(in, 1e6, 9.0);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.message.find("edge speed reverses"), std::string::npos);
  b = march_boundary_layer(stations(1e-4, 1.0, 20, flat), 0.0, 9.0);
  EXPECT_FALSE(b.ok);
}

}  // namespace
