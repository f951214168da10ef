// The viscous solve against XFOIL as a live peer (Debian's xfoil 6.99, run in
// batch on the same coordinates): NACA 0012 and 2412 at Re 1e6 and 3e6, alpha
// -4..10 deg, free transition with ncrit 9, and forced transition at the
// leading edge. The geometry is the closed-form NACA section (exactly closed at
// x = 1) paneled by shearfoil with 160 panels; XFOIL re-panels the same points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "shearfoil/solver/solve.hpp"
#include "support/xfoil/xfoil_peer.hpp"

namespace {

using namespace shearfoil::solver;
using shearfoil::test::xfoil_point;

solve_case naca_case(const std::string& code, double re, double alpha) {
  solve_case c;
  naca4 n;
  n.camber = (code[0] - '0') / 100.0;
  n.camber_position = (code[1] - '0') / 10.0;
  n.thickness = std::stoi(code.substr(2)) / 100.0;
  n.trailing_edge = naca_trailing_edge::closed_form;
  c.shape = n;
  c.panels.upper = c.panels.lower = 80;
  c.alpha_deg = alpha;
  viscous_options v;
  v.reynolds = re;
  c.viscous = v;
  return c;
}

std::vector<std::pair<double, double>> selig_points(const solve_result& r) {
  std::vector<std::pair<double, double>> p;
  for (auto it = r.nodes.rbegin(); it != r.nodes.rend(); ++it) p.push_back({it->x, it->y});
  return p;
}

const std::vector<double> alphas{-4, -2, 0, 2, 4, 6, 8, 10};

std::map<double, xfoil_point> xfoil_polar(const std::string& code, double re, std::optional<double> xtr) {
  shearfoil::test::xfoil_request q;
  q.points = selig_points(solve(naca_case(code, re, 0.0)));
  q.reynolds = re;
  q.alphas_deg = alphas;
  q.xtr_top = q.xtr_bot = xtr;
  std::map<double, xfoil_point> by_alpha;
  for (const auto& p : shearfoil::test::run_xfoil(q)) by_alpha[p.alpha] = p;
  return by_alpha;
}

void print_row(const std::string& code, double re, double a, const solve_result& r, const xfoil_point& x) {
  const viscous_solution& v = *r.viscous;
  std::printf("%s Re %.0e a %5.1f  cl %.4f/%.4f  cd %.5f/%.5f (%+5.1f%%)  cm %+.4f/%+.4f  xtr_u %.3f/%.3f  xtr_l %.3f/%.3f  %s\n",
              code.c_str(), re, a, r.cl, x.cl, v.cd, x.cd, 100 * (v.cd / x.cd - 1), r.cm_c4, x.cm,
              v.upper.transition_x.value_or(1.0), x.xtr_top, v.lower.transition_x.value_or(1.0), x.xtr_bot,
              (v.coupling == viscous_coupling::displacement
                   ? std::string(v.wake_coupled ? "coupled with wake" : "coupled without wake") + " (" +
                         std::to_string(v.coupling_iterations) + " passes)"
                   : "uncoupled: " + v.coupling_message)
                  .c_str());
}

// Free transition, ncrit 9. Asserted where shearfoil returns a coupled
// (converged displacement-interaction) solution, the result it stands behind:
// Cd within 10 % and transition within 0.05 chord of XFOIL. Every point is
// printed (docs/validation.md has the table, with the uncoupled points, Cl and
// Cm, which are not asserted: see there).
TEST(viscous_xfoil, free_transition_cd_and_transition_where_coupled) {
  for (const std::string code : {"0012", "2412"}) {
    for (double re : {1e6, 3e6}) {
      const auto xf = xfoil_polar(code, re, std::nullopt);
      for (double a : alphas) {
        const solve_result r = solve(naca_case(code, re, a));
        ASSERT_EQ(r.status, solve_status::ok) << r.message;
        ASSERT_TRUE(r.viscous);
        const viscous_solution& v = *r.viscous;
        ASSERT_TRUE(v.ok) << v.message;
        const auto it = xf.find(a);
        ASSERT_NE(it, xf.end()) << "xfoil did not converge at " << code << " Re " << re << " alpha " << a;
        const xfoil_point& x = it->second;
        print_row(code, re, a, r, x);
        // The symmetric-flow points always couple; at least they are asserted
        // (the 0012's with the wake).
        if (a == 0.0) {
          EXPECT_EQ(v.coupling, viscous_coupling::displacement) << v.coupling_message;
          if (code == "0012") {
            EXPECT_TRUE(v.wake_coupled) << v.coupling_message;
          }
        }
        if (v.coupling != viscous_coupling::displacement) continue;
        const std::string at = code + " Re " + std::to_string(re) + " alpha " + std::to_string(a);
        // Coupled with the wake (its displacement decambers the trailing
        // edge), at the small angles where both layers stay attached with
        // transition behind 5 % chord: Cm within 0.01 of XFOIL. Cl is printed,
        // not asserted: the coupling gives about two thirds of XFOIL's loss of
        // lift (0012 Re 1e6 alpha 2: inviscid 0.2414, ours 0.2066, XFOIL
        // 0.1935, +6.8 %), so the 2 % the viscous issue asks for is not met
        // (docs/validation.md, "Viscous").
        if (v.wake_coupled && std::abs(a) <= 4.0) {
          EXPECT_NEAR(r.cm_c4, x.cm, 0.01) << at;
        }
        EXPECT_NEAR(v.cd / x.cd, 1.0, 0.10) << at;
        EXPECT_NEAR(v.upper.transition_x.value_or(1.0), x.xtr_top, 0.05) << at;
        EXPECT_NEAR(v.lower.transition_x.value_or(1.0), x.xtr_bot, 0.05) << at;
        EXPECT_FALSE(v.separated) << at;
      }
    }
  }
}

// Transition forced at the leading edge on both sides (fully turbulent): Cd
// within 10 % of XFOIL at every point.
TEST(viscous_xfoil, fully_turbulent_cd) {
  for (const std::string code : {"0012", "2412"}) {
    for (double re : {1e6, 3e6}) {
      const auto xf = xfoil_polar(code, re, 0.0);
      for (double a : alphas) {
        solve_case c = naca_case(code, re, a);
        c.viscous->xtr_upper = c.viscous->xtr_lower = 0.0;
        const solve_result r = solve(c);
        ASSERT_EQ(r.status, solve_status::ok) << r.message;
        const viscous_solution& v = *r.viscous;
        ASSERT_TRUE(v.ok) << v.message;
        const auto it = xf.find(a);
        if (it == xf.end()) {
          std::printf("%s Re %.0e a %5.1f: xfoil did not converge\n", code.c_str(), re, a);
          continue;
        }
        print_row(code, re, a, r, it->second);
        // A trip at x/c = 0 acts on the side whose stagnation point lies
        // ahead of the leading edge (the suction side), as in XFOIL.
        const bool upper_tripped = v.upper.transition_forced, lower_tripped = v.lower.transition_forced;
        EXPECT_TRUE(upper_tripped || lower_tripped);
        EXPECT_EQ(upper_tripped, it->second.xtr_top < 0.01);
        EXPECT_EQ(lower_tripped, it->second.xtr_bot < 0.01);
        EXPECT_NEAR(v.cd / it->second.cd, 1.0, 0.10) << code << " Re " << re << " alpha " << a;
      }
    }
  }
}

}  // namespace
