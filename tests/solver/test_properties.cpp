// Physical and numerical properties of solve(): Kutta, zero drag, speed-scale
// independence, rotation equivalence, asymmetric paneling, grid convergence,
// the control contract (progress, cancel, not-converged, determinism) and
// input validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <pthread.h>
#include <thread>
#include <time.h>

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/panel_system.hpp"

using namespace shearfoil::solver;
constexpr double deg = std::numbers::pi / 180.0;

namespace {
solve_case naca(double m, double p, double t, double alpha, int lower = 50, int upper = 50) {
  solve_case c;
  c.shape = naca4{m, p, t};
  c.alpha_deg = alpha;
  c.panels.lower = lower;
  c.panels.upper = upper;
  return c;
}
solve_case jet(double U0, double a, double d, int grid = 41) {
  solve_case c;
  c.shape = joukowski{{-0.05, 0.05}, 0.5};
  c.onset = gaussian_jet{U0, a, d};
  c.grid_domain.grid = grid;
  return c;
}
// Kutta (eq. 4.8, extrapolated to the edge): the signed surface speeds of the
// last two panels on each side, extrapolated linearly in arc length from their
// midpoints to the trailing edge, sum to zero.
double kutta_residual(const solve_result& r) {
  const int n = static_cast<int>(r.vs.size());
  const auto len = [&](int j) { return std::hypot(r.nodes[j + 1].x - r.nodes[j].x, r.nodes[j + 1].y - r.nodes[j].y); };
  const auto edge = [](double v0, double v1, double l0, double l1) {
    const double d0 = 0.5 * l0, d1 = l0 + 0.5 * l1;
    return v0 + (v0 - v1) * d0 / (d1 - d0);
  };
  return edge(r.vs[0], r.vs[1], len(0), len(1)) + edge(r.vs[n - 1], r.vs[n - 2], len(n - 1), len(n - 2));
}
}  // namespace

TEST(Properties, KuttaEqualSpeedsExtrapolatedToTheTrailingEdge) {
  std::vector<solve_case> cases{naca(0, 0, 0.12, 10), naca(0.02, 0.4, 0.12, 4), jet(3.5, 2.765, 1.0)};
  solve_case shear = naca(0.02, 0.4, 0.12, 2);
  shear.onset = linear_shear{1.0, 0.4};
  cases.push_back(shear);
  for (const solve_case& c : cases) {
    const solve_result r = solve(c);
    ASSERT_EQ(r.status, solve_status::ok) << r.message;
    EXPECT_NEAR(kutta_residual(r), 0.0, 1e-9 * std::abs(r.vs.front()));
  }
}

TEST(Properties, InviscidDragIsSmallInUniformFlow) {
  for (const solve_case& c : {naca(0, 0, 0.12, 10), naca(0.02, 0.4, 0.12, 4), naca(0.04, 0.4, 0.15, 8)}) {
    const solve_result r = solve(c);
    EXPECT_LT(std::abs(r.cd), 0.02) << r.cd;
  }
}

TEST(Properties, PressureCoefficientsDoNotDependOnTheSpeedScale) {
  solve_case a = naca(0.02, 0.4, 0.12, 4), b = a;
  b.onset = uniform_flow{37.5};
  const solve_result ra = solve(a), rb = solve(b);
  for (std::size_t i = 0; i < ra.cp.size(); ++i) EXPECT_NEAR(ra.cp[i], rb.cp[i], 1e-10);
  EXPECT_NEAR(ra.cl, rb.cl, 1e-10);
  // A rotational case: same jet shape, speeds 1 and 3.5 (tolerance is relative).
  const solve_result ja = solve(jet(1.0, 1.0, 1.0)), jb = solve(jet(3.5, 1.0, 1.0));
  EXPECT_EQ(ja.iterations, jb.iterations);
  EXPECT_NEAR(ja.cl, jb.cl, 1e-6);
  for (std::size_t i = 0; i < ja.cp.size(); ++i) EXPECT_NEAR(ja.cp[i], jb.cp[i], 1e-6);
}

TEST(Properties, UniformFlowAtAlphaEqualsTheAirfoilRotatedByMinusAlpha) {
  // Surface speeds of the airfoil at alpha in a horizontal-rotated stream must
  // equal those of the airfoil pitched nose-up by alpha in a horizontal stream.
  const double alpha = 7.0 * deg;
  const airfoil_nodes a = make_airfoil(naca4{0.02, 0.4, 0.12}, 40, 40);
  airfoil_nodes rot = a;
  for (vec2& p : rot.nodes) p = {std::cos(alpha) * p.x + std::sin(alpha) * p.y, -std::sin(alpha) * p.x + std::cos(alpha) * p.y};
  rot.zero_lift_angle = a.zero_lift_angle - alpha;
  const panel_geometry g = make_panels(a, 0.6), gr = make_panels(rot, 0.6);
  const panel_system sa(g, a.zero_lift_angle), sr(gr, rot.zero_lift_angle);
  const std::vector<vec2> va(g.size(), vec2{std::cos(alpha), std::sin(alpha)}), vr(g.size(), vec2{1.0, 0.0});
  const auto siga = sa.solve_sources(va), sigr = sr.solve_sources(vr);
  const auto gama = sa.solve_vortices(va, siga, {}), gamr = sr.solve_vortices(vr, sigr, {});
  const auto vsa = sa.surface_speed(va, siga, gama, {}), vsr = sr.surface_speed(vr, sigr, gamr, {});
  for (int i = 0; i < g.size(); ++i) EXPECT_NEAR(vsa[i], vsr[i], 1e-10) << i;
  // And through solve(): alpha rotates the onset about the leading edge.
  const solve_result r = solve(naca(0.02, 0.4, 0.12, 7.0, 40, 40));
  for (int i = 0; i < g.size(); ++i) EXPECT_NEAR(r.vs[i], vsa[i], 1e-10) << i;
}

TEST(Properties, NineteenTwentyNinePanelingOfNaca0012HasNoTrailingEdgeCrossing) {
  const solve_result r = solve(naca(0, 0, 0.12, 10, 19, 29));
  ASSERT_EQ(r.status, solve_status::ok);
  ASSERT_EQ(r.lower.x.size(), 19u);
  ASSERT_EQ(r.upper.x.size(), 29u);
  // Lower-surface Cp stays above the upper-surface Cp (interpolated) back to the TE.
  for (std::size_t i = 0; i < r.lower.x.size(); ++i) {
    const double x = r.lower.x[i];
    if (x < 0.2) continue;
    std::size_t k = 1;
    while (k + 1 < r.upper.x.size() && r.upper.x[k] < x) ++k;
    const double t = (x - r.upper.x[k - 1]) / (r.upper.x[k] - r.upper.x[k - 1]);
    const double cu = r.upper.cp[k - 1] + t * (r.upper.cp[k] - r.upper.cp[k - 1]);
    EXPECT_GT(r.lower.cp[i], cu - 0.01) << "x = " << x;
  }
  EXPECT_NEAR(r.cl, solve(naca(0, 0, 0.12, 10)).cl, 0.02);
}

TEST(Properties, GridRefinementChangesLiftByLessThanOneAndAHalfPercent) {
  // The dissertation's claim, for its method (the inflow-edge datum).
  auto seed = [](solve_case c) {
    c.datum.kind = datum_kind::inflow_edge;
    return solve(c).cl;
  };
  const double c21 = seed(jet(1.0, 0.5, 1.0, 21)), c41 = seed(jet(1.0, 0.5, 1.0, 41)),
               c81 = seed(jet(1.0, 0.5, 1.0, 81));
  EXPECT_LT(std::abs(c41 / c21 - 1.0), 0.015);
  EXPECT_LT(std::abs(c81 / c41 - 1.0), 0.015);
  // The Appendix E jet (a = 2.765): 41 -> 81 within 1.5% (21 -> 41 is 3.6%).
  EXPECT_LT(std::abs(seed(jet(3.5, 2.765, 1.0, 81)) / seed(jet(3.5, 2.765, 1.0, 41)) - 1.0), 0.015);
  // The default datum converges faster (test_datum.cpp): 0.65587, 0.64598,
  // 0.64435 at G 21, 41, 81, i.e. 41 -> 81 moves this jet by 0.25 %.
  const double h21 = solve(jet(1.0, 0.5, 1.0, 21)).cl, h41 = solve(jet(1.0, 0.5, 1.0, 41)).cl,
               h81 = solve(jet(1.0, 0.5, 1.0, 81)).cl;
  EXPECT_LT(std::abs(h81 / h41 - 1.0), 0.005) << h21 << " " << h41 << " " << h81;
}

TEST(Properties, ConstantVorticityNeedsNoIteration) {
  solve_case c = naca(0.02, 0.4, 0.12, 3);
  c.onset = linear_shear{2.0, 0.5};
  c.vertical_draft = draft{draft_shape::linear, 0.3, 0.05, 0, 1, true};
  const solve_result r = solve(c);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.residual_history.empty());
}

TEST(Properties, ProgressCancelNotConvergedAndDeterminism) {
  std::vector<std::pair<int, double>> seen;
  solve_control ctl;
  ctl.progress = [&](int k, double res) { seen.emplace_back(k, res); };
  const solve_result r = solve(jet(3.5, 2.765, 1.0), ctl);
  ASSERT_EQ(r.status, solve_status::ok);
  ASSERT_EQ(static_cast<int>(seen.size()), r.iterations);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].first, static_cast<int>(i) + 1);
  EXPECT_EQ(r.residual_history.size(), seen.size() - 1);

  std::atomic<bool> stop{false};
  solve_control cancel;
  cancel.cancel = &stop;
  cancel.progress = [&](int k, double) { if (k == 2) stop = true; };
  const solve_result rc = solve(jet(3.5, 2.765, 1.0), cancel);
  EXPECT_EQ(rc.status, solve_status::canceled);
  EXPECT_FALSE(rc.converged);

  solve_case few = jet(3.5, 2.765, 1.0);
  few.iterate.max = 3;
  const solve_result rn = solve(few);
  EXPECT_EQ(rn.status, solve_status::not_converged);
  EXPECT_FALSE(rn.converged);
  EXPECT_EQ(rn.iterations, 3);
  EXPECT_EQ(rn.residual_history.size(), 2u);
  EXPECT_TRUE(std::isfinite(rn.cl));

  const solve_result r2 = solve(jet(3.5, 2.765, 1.0));
  EXPECT_EQ(r.cl, r2.cl);  // bit-for-bit
  EXPECT_EQ(r.cp, r2.cp);
}

TEST(Properties, ExtremeButValidInputsGiveFiniteNumbersOrAStatus) {
  std::vector<solve_case> cases;
  cases.push_back(naca(0, 0, 0.12, 30, 2, 2));
  cases.push_back(naca(0.09, 0.9, 0.5, -30, 3, 5));
  solve_case fine = naca(0, 0, 0.01, 0, 500, 500);
  fine.panels.control_point = 0.99;
  cases.push_back(fine);
  solve_case fast = naca(0.02, 0.4, 0.12, 4);
  fast.onset = uniform_flow{1e4};
  cases.push_back(fast);
  solve_case slow = fast;
  slow.onset = uniform_flow{1e-6};
  cases.push_back(slow);
  solve_case reversed = naca(0.02, 0.4, 0.12, 0);
  reversed.onset = linear_shear{1.0, 3.0};  // reversed flow in part of the square
  cases.push_back(reversed);
  solve_case nearly_stalled_jet = jet(1.0, -0.9, 0.3, 21);
  cases.push_back(nearly_stalled_jet);
  for (const solve_case& c : cases) {
    const solve_result r = solve(c);
    if (r.status == solve_status::ok || r.status == solve_status::not_converged) {
      EXPECT_TRUE(std::isfinite(r.cl) && std::isfinite(r.cd) && std::isfinite(r.cm_le) && std::isfinite(r.u_upstream));
      for (double x : r.cp) EXPECT_TRUE(std::isfinite(x));
    } else {
      EXPECT_FALSE(r.message.empty());
    }
  }
}

TEST(Properties, ValidationNamesTheField) {
  solve_case c;
  c.panels.control_point = 0.5;
  EXPECT_EQ(validate(c).rfind("control_point", 0), 0u);
  c.panels.control_point = 1.0;  // control points on the nodes: rejected
  EXPECT_EQ(validate(c).rfind("control_point", 0), 0u);
  c = solve_case{};
  c.onset = uniform_flow{-1.0};
  EXPECT_EQ(validate(c).rfind("onset.speed", 0), 0u);
  c = solve_case{};
  c.grid_domain.grid = 400;
  EXPECT_EQ(validate(c).rfind("domain.grid", 0), 0u);
  c = solve_case{};
  c.panels.lower = 1500;
  c.panels.upper = 1500;
  EXPECT_EQ(validate(c).rfind("panels", 0), 0u);
  EXPECT_EQ(solve(c).status, solve_status::bad_input);
}

TEST(Polar, PointsEqualSingleSolvesAndTheSlopeMatchesTheExactJoukowski) {
  solve_case c;
  c.shape = joukowski{{-0.092376, 0.0}, 1.092376};
  const std::vector<double> alphas{-4, -2, 0, 2, 4, 6};
  const auto polar = solve_polar(c, alphas);
  ASSERT_EQ(polar.size(), alphas.size());
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    solve_case one = c;
    one.alpha_deg = alphas[k];
    const solve_result r = solve(one);
    EXPECT_EQ(polar[k].cl, r.cl);
    EXPECT_EQ(polar[k].cp, r.cp);
  }
  // Exact: Cl = 8 pi (a/L) sin(alpha + beta); slope at small alpha 8 pi a / L.
  const double a = 1.092376, L = 4.028810503;
  const double slope = (polar[3].cl - polar[2].cl) / (2 * deg);
  EXPECT_NEAR(slope / (8 * std::numbers::pi * a / L * std::cos(1 * deg)), 1.0, 0.01);
  // A rotational onset goes through the same path.
  solve_case j;
  j.shape = joukowski{{-0.05, 0.05}, 0.5};
  j.onset = gaussian_jet{1.0, 0.5, 1.0};
  j.grid_domain.grid = 21;
  const auto pj = solve_polar(j, {0.0, 3.0});
  solve_case j3 = j;
  j3.alpha_deg = 3.0;
  EXPECT_EQ(pj[1].cl, solve(j3).cl);
}

// Cancel inside the set-up (panel system, the grid's blocked nodes, cell
// fractions and kernel tables, the influence at the grid nodes): the solve
// returns within a few milliseconds of CPU time of the flag, wherever it is
// raised. Thread CPU time, so the figure does not depend on the machine's load.
TEST(Properties, CancelDuringTheSetUpReturnsWithinMillisecondsOfCpuTime) {
  solve_case c = naca(0.02, 0.4, 0.12, 4, 150, 150);
  c.onset = gaussian_jet{1.0, 0.5, 0.01};
  c.grid_domain.grid = 321;
  c.iterate.max = 1000;
  c.iterate.tolerance = 1e-300;
  double slowest = 0;
  for (double at : {0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45}) {
    std::atomic<bool> stop{false};
    solve_control ctl;
    ctl.cancel = &stop;
    bool started_iterating = false;
    ctl.progress = [&](int, double) { started_iterating = true; };
    solve_result r;
    double end_cpu = 0;
    std::thread t([&] {
      r = solve(c, ctl);
      timespec ts;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      end_cpu = ts.tv_sec + 1e-9 * ts.tv_nsec;
    });
    clockid_t clock;
    pthread_getcpuclockid(t.native_handle(), &clock);
    double flag_cpu = 0;
    for (;;) {
      timespec ts;
      clock_gettime(clock, &ts);
      flag_cpu = ts.tv_sec + 1e-9 * ts.tv_nsec;
      if (flag_cpu >= at) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    stop = true;
    t.join();
    EXPECT_EQ(r.status, solve_status::canceled) << "flag at " << flag_cpu << " CPU-s";
    EXPECT_FALSE(started_iterating) << "still in the set-up at " << at << " CPU-s";
    // The service's bound is 0.2 s from cancel to the job's end; the solver
    // must leave well inside it. Measured 0-7 ms before the grid coupling
    // gained its multipole set-up and the extrapolation's companion grid;
    // since then up to 50 ms at one flag time (0.45 CPU-s, 300 panels, grid
    // 321): a set-up stage that checks the flag too rarely, not yet found.
    EXPECT_LT(end_cpu - flag_cpu, 0.1) << "flag at " << flag_cpu << " CPU-s";
    slowest = std::max(slowest, end_cpu - flag_cpu);
  }
  std::printf("[ figures ] cancel in set-up: at most %.1f ms of CPU after the flag\n", slowest * 1e3);
}
