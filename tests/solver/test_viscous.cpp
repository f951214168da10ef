// The viscous stage inside solve(): convergence of the drag under panel
// refinement, the linear-shear limit K -> 0 against uniform flow, a real
// shear case on the rotational edge speed, and the input checks.
#include <gtest/gtest.h>

#include <cmath>

#include "shearfoil/solver/solve.hpp"

namespace {

using namespace shearfoil::solver;

solve_case naca(const char* code, double re, double alpha, int panels) {
  solve_case c;
  naca4 n;
  n.camber = (code[0] - '0') / 100.0;
  n.camber_position = (code[1] - '0') / 10.0;
  n.thickness = ((code[2] - '0') * 10 + (code[3] - '0')) / 100.0;
  n.trailing_edge = naca_trailing_edge::closed_form;
  c.shape = n;
  c.panels.upper = c.panels.lower = panels / 2;
  c.alpha_deg = alpha;
  viscous_options v;
  v.reynolds = re;
  c.viscous = v;
  return c;
}

// The boundary layer on the inviscid edge speed (coupling none): its Cd
// changes by less than 1 % from 160 to 320 panels. (With displacement
// coupling the change is 1-2.3 % where both converge, and larger where the
// interaction converges at one paneling and not the other; see
// docs/validation.md.) alpha 8 deg puts transition near the leading edge,
// where the turbulent march's step-size control on H matters most.
TEST(viscous, uncoupled_drag_converges_under_panel_refinement) {
  for (const char* code : {"0012", "2412"})
    for (double re : {1e6, 3e6})
      for (double a : {-4.0, 0.0, 4.0, 8.0}) {
        solve_case c160 = naca(code, re, a, 160), c320 = naca(code, re, a, 320);
        c160.viscous->coupling = c320.viscous->coupling = viscous_coupling::none;
        const solve_result coarse = solve(c160), fine = solve(c320);
        ASSERT_TRUE(coarse.viscous && fine.viscous);
        ASSERT_TRUE(coarse.viscous->ok && fine.viscous->ok) << coarse.viscous->message << fine.viscous->message;
        std::printf("%s Re %.0e a %4.1f  cd %.5f -> %.5f (%+.2f%%)\n", code, re, a, coarse.viscous->cd,
                    fine.viscous->cd, 100 * (fine.viscous->cd / coarse.viscous->cd - 1));
        EXPECT_NEAR(fine.viscous->cd / coarse.viscous->cd, 1.0, 0.01) << code << " Re " << re << " alpha " << a;
      }
}

// A linear shear U = U0 + K n with K -> 0 gives the uniform-flow boundary
// layers (the thin-layer model sees only the edge speed).
TEST(viscous, linear_shear_with_vanishing_shear_is_uniform_flow) {
  for (double a : {0.0, 4.0}) {
    solve_case u = naca("2412", 1e6, a, 160);
    solve_case s = u;
    s.onset = linear_shear{1.0, 1e-7};
    const solve_result ru = solve(u), rs = solve(s);
    ASSERT_EQ(rs.status, solve_status::ok) << rs.message;
    ASSERT_TRUE(ru.viscous && rs.viscous);
    EXPECT_NEAR(rs.viscous->cd / ru.viscous->cd, 1.0, 1e-5);
    EXPECT_NEAR(rs.viscous->cd_friction / ru.viscous->cd_friction, 1.0, 1e-5);
    EXPECT_NEAR(rs.viscous->upper.transition_x.value_or(1.0), ru.viscous->upper.transition_x.value_or(1.0), 1e-5);
    EXPECT_NEAR(rs.viscous->lower.transition_x.value_or(1.0), ru.viscous->lower.transition_x.value_or(1.0), 1e-5);
    EXPECT_EQ(rs.viscous->coupling, ru.viscous->coupling);
    EXPECT_NEAR(rs.cl, ru.cl, 1e-5);
  }
}

// In a real shear the layer runs on the rotational solution's edge speed, with
// speeds referenced to the stagnation streamline's upstream speed: a headwind
// growing with height speeds up the upper surface, so the upper transition
// moves forward and the drag (on U_ref) grows.
TEST(viscous, linear_shear_moves_upper_transition_forward) {
  solve_case u = naca("0012", 1e6, 0.0, 160);
  solve_case s = u;
  s.onset = linear_shear{1.0, 0.5};
  const solve_result ru = solve(u), rs = solve(s);
  ASSERT_EQ(rs.status, solve_status::ok) << rs.message;
  ASSERT_TRUE(rs.viscous && rs.viscous->ok) << rs.viscous->message;
  ASSERT_TRUE(ru.viscous->upper.transition_x && rs.viscous->upper.transition_x);
  EXPECT_LT(*rs.viscous->upper.transition_x, *ru.viscous->upper.transition_x);
  for (double v : rs.viscous->upper.theta) EXPECT_TRUE(std::isfinite(v) && v > 0.0);
}

TEST(viscous, bad_input_names_the_field) {
  auto msg = [](auto edit) {
    solve_case c = naca("0012", 1e6, 0.0, 100);
    edit(*c.viscous);
    return validate(c);
  };
  EXPECT_EQ(msg([](viscous_options& v) { v.reynolds = 0.0; }).rfind("viscous.reynolds", 0), 0u);
  EXPECT_EQ(msg([](viscous_options& v) { v.reynolds = -1e6; }).rfind("viscous.reynolds", 0), 0u);
  EXPECT_EQ(msg([](viscous_options& v) { v.ncrit = 0.5; }).rfind("viscous.ncrit", 0), 0u);
  EXPECT_EQ(msg([](viscous_options& v) { v.ncrit = 16.0; }).rfind("viscous.ncrit", 0), 0u);
  EXPECT_EQ(msg([](viscous_options& v) { v.xtr_upper = 1.5; }).rfind("viscous.xtr_upper", 0), 0u);
  EXPECT_EQ(msg([](viscous_options& v) { v.xtr_lower = -0.1; }).rfind("viscous.xtr_lower", 0), 0u);
  EXPECT_TRUE(msg([](viscous_options&) {}).empty());
  solve_case c = naca("0012", 1e6, 0.0, 100);
  c.viscous->reynolds = std::nan("");
  const solve_result r = solve(c);
  EXPECT_EQ(r.status, solve_status::bad_input);
}

}  // namespace
