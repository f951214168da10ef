// The rotational station model: a station's non-uniform relative wind over
// the whole square as a sampled onset (tabulated stream function, numerical
// vorticity, inflow edges found from V0 . n), solved with the rotational
// iteration. Checked against the analytic onsets it must reproduce (a sampled
// copy of an analytic onset gives the analytic answer), against the exact
// linear-centre model on linear fields, on constant fields against the
// uniform-flow answer, and on the built-in microburst for the dissertation's
// crossing shape and its Fig. 5.18 comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/flight.hpp"
#include "shearfoil/solver/onset.hpp"
#include "solver/flight_fixtures.hpp"

using namespace shearfoil::solver;
using namespace shearfoil::solver::testing;

namespace {

constexpr double deg = std::numbers::pi / 180.0;
constexpr double ft = metres_per_foot;

// Solves `c` twice: with its analytic onset, and with a sampled copy of it.
std::pair<solve_result, solve_result> analytic_and_sampled(const solve_case& c) {
  solve_status st;
  std::string msg;
  const prepared_airfoil pa = prepare(c, st, msg);
  EXPECT_EQ(st, solve_status::ok) << msg;
  const onset_field analytic(c.onset, c.vertical_draft, c.alpha_deg * deg, c.grid_domain.size);
  const sampled_onset sampled([&](vec2 p) { return analytic.velocity(p); }, c.grid_domain);
  return {solve(pa, c, analytic), solve(pa, c, sampled)};
}

}  // namespace

TEST(SampledOnset, StreamFunctionOfADivergenceFreeFieldMatchesTheClosedForm) {
  // A jet with a cosine downdraft at 4 degrees: curved streamlines, inflow on
  // the left and top edges.
  draft d;
  d.shape = draft_shape::cosine;
  d.speed = 0.3;
  const onset_field a(gaussian_jet{3.5, 2.765, 1.0}, d, 4.0 * deg, 10.0);
  const sampled_onset s([&](vec2 p) { return a.velocity(p); }, domain{10.0, 41, {0.0, 0.0}});
  double worst = 0.0;
  for (double x = -5.0; x <= 5.0; x += 0.37)
    for (double y = -5.0; y <= 5.0; y += 0.41) worst = std::max(worst, std::abs(s.stream_function({x, y}) - a.stream_function({x, y})));
  // psi spans about 55 over the square; Simpson on h = 0.125 and third-order
  // Catmull-Rom interpolation: 6e-4 (7.6e-5 with refine 4, 9.4e-6 with 8).
  EXPECT_LT(worst, 1e-3);
  EXPECT_NEAR(s.stream_function({0.0, 0.0}), 0.0, 1e-12);
  EXPECT_NEAR(s.vorticity({0.3, -0.2}), a.vorticity({0.3, -0.2}), 1e-5);
  EXPECT_FALSE(s.constant_vorticity());
}

TEST(SampledOnset, InflowEdgesFollowTheFlowAcrossTheBoundary) {
  const domain sq{10.0, 11, {0.0, 0.0}};
  auto edges = [&](const onset_model& m) {
    int bottom = 0, left = 0, top = 0;
    for (const boundary_node& b : inflow_boundary(m, sq, 11)) {
      if (b.i == 0) ++left;
      else if (b.j == 0) ++bottom;
      else if (b.j == 10) ++top;
    }
    return std::array<int, 3>{bottom, left, top};
  };
  draft down;
  down.speed = 0.2;
  draft up = down;
  up.downward = false;
  EXPECT_EQ(edges(onset_field(uniform_flow{1.0}, std::nullopt, 0.0, 10.0)), (std::array<int, 3>{0, 11, 0}));
  EXPECT_EQ(edges(onset_field(uniform_flow{1.0}, down, 0.0, 10.0)), (std::array<int, 3>{0, 11, 10}));
  EXPECT_EQ(edges(onset_field(uniform_flow{1.0}, up, 0.0, 10.0)), (std::array<int, 3>{10, 11, 0}));
  // Nose-up attitude: the onset comes from below, so the bottom edge is inflow.
  EXPECT_EQ(edges(onset_field(uniform_flow{1.0}, std::nullopt, 5.0 * deg, 10.0)), (std::array<int, 3>{10, 11, 0}));
}

TEST(SampledOnset, ASampledCopyOfAnAnalyticOnsetGivesTheAnalyticAnswer) {
  struct named {
    const char* name;
    solve_case c;
  };
  std::vector<named> cases;
  {
    solve_case c = cambered_joukowski(0.0);
    c.onset = gaussian_jet{3.5, 2.765, 1.0};  // Appendix E
    c.datum.kind = datum_kind::inflow_edge;   // a sampled onset is always transported from the inflow edge
    cases.push_back({"Appendix E jet", c});
  }
  {
    solve_case c = cambered_joukowski(0.0);
    c.onset = uniform_flow{6.0};
    draft d;
    d.shape = draft_shape::cosine;
    d.speed = 2.3213;
    c.vertical_draft = d;  // Fig. 5.13
    cases.push_back({"Fig. 5.13 cosine downdraft", c});
  }
  {
    solve_case c = cambered_joukowski(4.0);
    c.onset = linear_shear{1.0, 0.5};  // constant vorticity: the sampled copy iterates anyway
    cases.push_back({"linear shear at 4 deg", c});
  }
  for (const named& n : cases) {
    const auto [a, s] = analytic_and_sampled(n.c);
    ASSERT_EQ(a.status, solve_status::ok) << n.name << ": " << a.message;
    ASSERT_EQ(s.status, solve_status::ok) << n.name << ": " << s.message;
    std::printf("  %-28s Cl analytic %.5f sampled %.5f, U(y_inf) %.5f / %.5f, iterations %d / %d\n", n.name, a.cl,
                s.cl, a.u_upstream, s.u_upstream, a.iterations, s.iterations);
    EXPECT_NEAR(s.cl, a.cl, 2e-3 * std::max(1.0, std::abs(a.cl))) << n.name;
    EXPECT_NEAR(s.cm_le, a.cm_le, 2e-3 * std::max(1.0, std::abs(a.cm_le))) << n.name;
    EXPECT_NEAR(s.u_upstream, a.u_upstream, 1e-3 * a.u_upstream) << n.name;
  }
}

TEST(RotationalStation, ConstantFieldGivesTheUniformFlowAnswerAtTheRelativeWind) {
  // 6 m/s headwind component and a 4 m/s downdraft at V_air = 50 m/s.
  crossing_options o;
  o.base = cambered_joukowski(3.0);
  o.base.grid_domain = {50.0, 41, {0.0, 0.0}};
  o.airspeed = 50.0;
  o.x = {0.0};
  o.altitudes = {300.0};
  o.keep_results = true;
  const crossing_table t = solve_crossing(constant_field(-6.0, -4.0), o);
  ASSERT_EQ(t.rows.size(), 1u);
  ASSERT_EQ(t.results.size(), 1u);
  const crossing_row& r = t.rows[0];
  ASSERT_EQ(r.status, solve_status::ok) << r.message;
  EXPECT_TRUE(r.converged);
  const double q = std::hypot(56.0, -4.0) / 50.0, theta = std::atan2(-4.0, 56.0) / deg;
  EXPECT_NEAR(r.local_speed, q, 1e-12);
  EXPECT_NEAR(r.flow_angle_deg, theta, 1e-10);
  solve_case u = o.base;
  u.alpha_deg = 3.0 + theta;
  u.onset = uniform_flow{q};
  const solve_result ref = solve(u);
  EXPECT_NEAR(r.cl, ref.cl, 1e-6);
  EXPECT_NEAR(r.cm_le, ref.cm_le, 1e-6);
  EXPECT_NEAR(r.cl_prime, q * q * (ref.cl * std::cos(theta * deg) + ref.cd * std::sin(theta * deg)), 1e-6);
  // The kept result has the surface, referenced to V_air.
  EXPECT_EQ(t.results[0].cp.size(), 100u);
  EXPECT_FALSE(t.results[0].reference_is_stagnation);
  EXPECT_DOUBLE_EQ(t.results[0].reference_speed, 1.0);
}

TEST(RotationalStation, LinearFieldAgreesWithTheExactLinearCentreModel) {
  // u = -8 + 0.02 z, w = -3 + 0.01 x (m/s, z and x in m): vorticity -0.01 1/s,
  // i.e. 3e-4 in units of V_air/chord -- stronger than JAWS.
  const wind_model wind = linear_field(-8.0, 0.02, -3.0, 0.01);
  for (double alpha : {0.0, 5.0}) {
    crossing_options o;
    o.base = cambered_joukowski(alpha);
    o.base.grid_domain = {50.0, 41, {0.0, 0.0}};
    o.x = {-500.0, 0.0, 700.0};
    o.altitudes = {250.0};
    o.model = station_model::rotational;
    const crossing_table tr = solve_crossing(wind, o);
    o.model = station_model::linear_center;
    const crossing_table tl = solve_crossing(wind, o);
    for (std::size_t k = 0; k < tr.rows.size(); ++k) {
      ASSERT_EQ(tr.rows[k].status, solve_status::ok) << tr.rows[k].message;
      ASSERT_EQ(tl.rows[k].status, solve_status::ok) << tl.rows[k].message;
      std::printf("  alpha %.0f x %6.0f: Cl' rotational %.5f linear-centre %.5f; Cm_le' %.5f / %.5f\n", alpha,
                  tr.rows[k].x, tr.rows[k].cl_prime, tl.rows[k].cl_prime, tr.rows[k].cm_le_prime,
                  tl.rows[k].cm_le_prime);
      EXPECT_NEAR(tr.rows[k].cl_prime, tl.rows[k].cl_prime, 3e-3 * std::abs(tl.rows[k].cl_prime));
      EXPECT_NEAR(tr.rows[k].cm_le_prime, tl.rows[k].cm_le_prime, 3e-3 * std::abs(tl.rows[k].cm_le_prime));
    }
  }
}

TEST(RotationalStation, MicroburstCrossingHasTheDissertationsShapeAndShearAddsLittle) {
  // The reference crossing (as in the benchmarks): the built-in microburst, V_air = 100 m/s, altitudes
  // 250-1750 ft, alpha 0 and 5 deg, the seed's 10 ft chord and 50-chord square.
  const wind_model wind = default_microburst();
  const double R = std::get<microburst>(wind).radius;
  for (double alpha : {0.0, 5.0}) {
    crossing_options o;
    o.base = cambered_joukowski(alpha);
    o.base.grid_domain = {50.0, 41, {0.0, 0.0}};
    o.airspeed = 100.0;
    for (int i = -8; i <= 8; ++i) o.x.push_back(250.0 * i);
    o.altitudes = {250 * ft, 750 * ft, 1250 * ft, 1750 * ft};
    const crossing_table tr = solve_crossing(wind, o);
    const crossing_table tu = solve_crossing_uniform(wind, o);
    ASSERT_EQ(tr.status, solve_status::ok) << tr.message;
    const std::size_t n = o.x.size(), mid = n / 2;
    double worst = 0.0;
    std::printf("alpha = %.0f deg: Cl' with shear (rotational) / without (uniform centre wind)\n", alpha);
    for (std::size_t a = 0; a < o.altitudes.size(); ++a) {
      const crossing_row* row = &tr.rows[a * n];
      const crossing_row* ref = &tu.rows[a * n];
      double drop = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(row[i].status, solve_status::ok) << row[i].message;
        EXPECT_TRUE(row[i].converged);
        worst = std::max(worst, std::abs(row[i].cl_prime - ref[i].cl_prime));
        drop = std::max(drop, row[0].cl_prime - row[i].cl_prime);
        if (i % 4 == 0)
          std::printf("  %5.0f ft x %6.0f m: Cl' %.4f / %.4f  Cm_le' %.4f / %.4f\n", o.altitudes[a] / ft,
                      row[i].x, row[i].cl_prime, ref[i].cl_prime, row[i].cm_le_prime, ref[i].cm_le_prime);
      }
      std::printf("  -> %4.0f ft: Cl' entry %.4f centre %.4f (drop %.1f%%), largest drop %.1f%%\n",
                  o.altitudes[a] / ft, row[0].cl_prime, row[mid].cl_prime,
                  100.0 * (row[0].cl_prime - row[mid].cl_prime) / row[0].cl_prime, 100.0 * drop / row[0].cl_prime);
      // Shape (as for the uniform model): lift lost passing the centre, least
      // lift within the downburst core, nose-up moment at the centre.
      std::size_t imin = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (row[i].cl_prime < row[imin].cl_prime) imin = i;
      EXPECT_LT(row[mid].cl_prime, row[0].cl_prime);
      EXPECT_LE(std::abs(row[imin].x), R);
      EXPECT_GT(row[mid].cm_le_prime, row[0].cm_le_prime);
      EXPECT_GT(drop / row[0].cl_prime, 0.2);
    }
    // Fig. 5.18: the area integral of a JAWS-strength field adds little.
    std::printf("  max |Cl'(shear) - Cl'(no shear)| = %.5f\n", worst);
    EXPECT_LT(worst, 0.02);
  }
}

TEST(RotationalStation, PreparedGridGivesTheSameBitsAsAFreshSolve) {
  solve_case c = cambered_joukowski(2.0);
  c.onset = gaussian_jet{3.5, 2.765, 1.0};
  c.want_field = true;
  solve_status st;
  std::string msg;
  prepared_airfoil pa = prepare(c, st, msg);
  ASSERT_EQ(st, solve_status::ok) << msg;
  const solve_result fresh = solve(pa, c);
  prepare_grid(pa, c.grid_domain, true);
  const solve_result again = solve(pa, c);
  ASSERT_EQ(fresh.status, solve_status::ok);
  EXPECT_EQ(fresh.cl, again.cl);
  EXPECT_EQ(fresh.cm_le, again.cm_le);
  EXPECT_EQ(fresh.iterations, again.iterations);
  EXPECT_EQ(fresh.cp, again.cp);
  ASSERT_TRUE(fresh.field && again.field);
  EXPECT_EQ(fresh.field->vorticity, again.field->vorticity);
  EXPECT_EQ(fresh.field->u, again.field->u);
  // Another square: the prepared parts are not used, the answer is still right.
  solve_case d = c;
  d.grid_domain.size = 12.0;
  EXPECT_EQ(solve(pa, d).cl, solve(d).cl);
}

TEST(RotationalStation, StationLiftConvergesAsTheGridAndPanelsAreRefined) {
  // One station low in the outflow (250 ft, 600 m before the centre), 5 deg.
  const wind_model wind = default_microburst();
  auto cl_prime = [&](int panels, int grid) {
    crossing_options o;
    o.base = cambered_joukowski(5.0);
    o.base.panels.upper = o.base.panels.lower = panels / 2;
    o.base.grid_domain = {50.0, grid, {0.0, 0.0}};
    o.x = {-600.0};
    o.altitudes = {250 * ft};
    const crossing_table t = solve_crossing(wind, o);
    EXPECT_EQ(t.rows[0].status, solve_status::ok) << t.rows[0].message;
    return t.rows[0].cl_prime;
  };
  const double g21 = cl_prime(100, 21), g41 = cl_prime(100, 41), g81 = cl_prime(100, 81);
  std::printf("  grid 21/41/81: Cl' %.5f %.5f %.5f\n", g21, g41, g81);
  EXPECT_LT(std::abs(g81 - g41), 5e-4 * g81);
  EXPECT_LT(std::abs(g41 - g21), 5e-4 * g81);
  const double p50 = cl_prime(50, 41), p200 = cl_prime(200, 41), p400 = cl_prime(400, 41);
  std::printf("  panels 50/100/200/400: Cl' %.5f %.5f %.5f %.5f\n", p50, g41, p200, p400);
  EXPECT_LT(std::abs(p400 - p200), std::abs(p200 - g41) + 1e-4);
  EXPECT_LT(std::abs(p400 - p200), 3e-3 * p400);
}

TEST(RotationalStation, ASquareReachingBelowTheGroundIsAFailedRowNotAnAnswer) {
  // 10 ft chord, 50-chord square: its lower edge is 250 ft below the station.
  crossing_options o;
  o.base = cambered_joukowski(0.0);
  o.base.grid_domain = {50.0, 21, {0.0, 0.0}};
  o.x = {0.0};
  o.altitudes = {250 * ft, 200 * ft};
  o.keep_results = true;
  const crossing_table t = solve_crossing(default_microburst(), o);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].status, solve_status::ok) << t.rows[0].message;  // exactly at the ground
  EXPECT_EQ(t.rows[1].status, solve_status::bad_input);
  EXPECT_NE(t.rows[1].message.find("below the ground"), std::string::npos) << t.rows[1].message;
  EXPECT_EQ(t.results[1].status, solve_status::bad_input);
  EXPECT_EQ(t.status, solve_status::ok);  // per-row failure
}

TEST(RotationalStation, AStationPolarEqualsOneCrossingPerAttitude) {
  crossing_options o;
  o.base = cambered_joukowski(0.0);
  o.base.grid_domain = {50.0, 21, {0.0, 0.0}};
  o.x = {-500.0, 400.0};
  o.altitudes = {300.0};
  o.attitudes_deg = {-2.0, 3.0, 7.5};
  int calls = 0;
  o.progress = [&](int done, int total) {
    EXPECT_EQ(done, ++calls);
    EXPECT_EQ(total, 6);
  };
  const crossing_table polar = solve_crossing(default_microburst(), o);
  ASSERT_EQ(polar.rows.size(), 6u);
  for (std::size_t i = 0; i < o.x.size(); ++i)
    for (std::size_t a = 0; a < o.attitudes_deg.size(); ++a) {
      crossing_options one = o;
      one.attitudes_deg.clear();
      one.progress = nullptr;
      one.base.alpha_deg = o.attitudes_deg[a];
      one.x = {o.x[i]};
      const crossing_table alone = solve_crossing(default_microburst(), one);  // kept: `single` refers into it
      const crossing_row& single = alone.rows.at(0);
      const crossing_row& row = polar.rows[i * 3 + a];
      ASSERT_EQ(row.status, solve_status::ok) << row.message;
      EXPECT_EQ(row.alpha_deg, o.attitudes_deg[a]);
      EXPECT_EQ(row.x, o.x[i]);
      EXPECT_EQ(row.cl_prime, single.cl_prime);
      EXPECT_EQ(row.cm_le_prime, single.cm_le_prime);
    }
  // Lift rises with the attitude at each station.
  EXPECT_LT(polar.rows[0].cl_prime, polar.rows[1].cl_prime);
  EXPECT_LT(polar.rows[1].cl_prime, polar.rows[2].cl_prime);
}
