// The viscous stage inside solve(): convergence of the drag under panel
// refinement, the linear-shear limit K -> 0 against uniform flow, a real
// shear case on the rotational edge speed, and the input checks.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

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
// Mirror symmetry: the NACA 0012 paneled symmetrically (node k is the mirror
// of node N - k) in uniform flow at -alpha is the mirror image of the flow at
// +alpha, so Cl and Cm must be odd in alpha, Cd even, and the transition
// points swap sides. Uncoupled, the difference is the inviscid solution's
// round-off, amplified by the march (measured: 5.6e-10 of Cl, 7e-8 of Cd,
// 5e-8 chord in transition). Coupled, the iteration at
// -alpha follows the mirror of the one at +alpha pass by pass, and amplifies
// that seed (measured: at most 1.8e-6 of Cl, at Re 3e6 alpha 4; it was 2.1e-2
// of Cl at Re 1e6 alpha 2 while the coupling used the vortex system that
// drops the last panel's normal row, panel_system::solve_vortices_symmetric).
TEST(viscous, symmetric_section_is_odd_in_alpha) {
  for (double re : {1e6, 3e6})
    for (double a : {2.0, 4.0})
      for (auto coupling : {viscous_coupling::none, viscous_coupling::displacement}) {
        const double tol = coupling == viscous_coupling::none ? 3e-7 : 1e-5;
        solve_case cp = naca("0012", re, a, 160), cm = naca("0012", re, -a, 160);
        cp.viscous->coupling = cm.viscous->coupling = coupling;
        const solve_result p = solve(cp), m = solve(cm);
        ASSERT_EQ(p.status, solve_status::ok) << p.message;
        ASSERT_EQ(m.status, solve_status::ok) << m.message;
        ASSERT_TRUE(p.viscous && m.viscous);
        const viscous_solution &vp = *p.viscous, &vm = *m.viscous;
        ASSERT_TRUE(vp.ok && vm.ok) << vp.message << vm.message;
        const std::string at = "Re " + std::to_string(re) + " alpha " + std::to_string(a) +
                               (coupling == viscous_coupling::none ? " uncoupled" : " coupled");
        // The same interaction outcome on both sides (coupled with the wake at
        // these angles, 20-31 passes).
        EXPECT_EQ(vp.coupling, vm.coupling) << at;
        EXPECT_EQ(vp.wake_coupled, vm.wake_coupled) << at;
        EXPECT_EQ(vp.coupling_iterations, vm.coupling_iterations) << at;
        if (coupling == viscous_coupling::displacement && !(re == 1e6 && a == 4.0)) {
          EXPECT_EQ(vp.coupling, viscous_coupling::displacement) << at << ": " << vp.coupling_message;
          EXPECT_TRUE(vp.wake_coupled) << at;
        }
        EXPECT_NEAR(p.cl + m.cl, 0.0, tol * std::abs(p.cl)) << at;
        EXPECT_NEAR(p.cm_c4 + m.cm_c4, 0.0, tol * std::abs(p.cl)) << at;
        EXPECT_NEAR(vp.cd, vm.cd, tol * vp.cd) << at;
        EXPECT_NEAR(vp.cd_friction, vm.cd_friction, tol * vp.cd) << at;
        EXPECT_NEAR(vp.upper.transition_x.value_or(1.0), vm.lower.transition_x.value_or(1.0), tol) << at;
        EXPECT_NEAR(vp.lower.transition_x.value_or(1.0), vm.upper.transition_x.value_or(1.0), tol) << at;
      }
}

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
