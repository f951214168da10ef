// Flights through wind fields: the station transform (frames, flight
// direction, attitude, vorticity, the four-corner rule on the seed's square)
// and the crossing sweep with the uniform-centre-wind model (constant fields
// give the uniform-flow answer; the built-in microburst's crossing has the
// dissertation's shape; failures, progress and cancel per station).
#include <gtest/gtest.h>

#include <atomic>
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

}  // namespace

TEST(Flight, CalmAirGivesTheUniformOnsetAtTheAttitude) {
  const wind_model calm = constant_field(0.0, 0.0);
  for (double a : {0.0, 5.0, -7.0}) {
    station_options o;
    o.alpha_deg = a;
    const onset_field ref(uniform_flow{1.0}, std::nullopt, a * deg, 50.0);
    const std::vector<vec2> pts{{0, 0}, {1, 0}, {0.3, 0.05}, {-20, 17}};
    const auto v = station_wind(calm, {0.0, 300.0}, 3.048, 100.0, pts, o);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      EXPECT_NEAR(v[i].x, ref.velocity(pts[i]).x, 1e-14);
      EXPECT_NEAR(v[i].y, ref.velocity(pts[i]).y, 1e-14);
    }
  }
}

TEST(Flight, RelativeWindDependsOnTheFlightDirection) {
  const wind_model wind = constant_field(5.0, -3.0);
  station_options east, west;
  west.direction = -1;
  const auto a = station_wind(wind, {0.0, 300.0}, 3.048, 100.0, {{0.5, 0.0}}, east);
  const auto b = station_wind(wind, {0.0, 300.0}, 3.048, 100.0, {{0.5, 0.0}}, west);
  EXPECT_NEAR(a[0].x, 0.95, 1e-14);  // flying with the wind: a tailwind
  EXPECT_NEAR(a[0].y, -0.03, 1e-14);
  EXPECT_NEAR(b[0].x, 1.05, 1e-14);  // against it: a headwind
  EXPECT_NEAR(b[0].y, -0.03, 1e-14);
  // Downstream (airfoil x > 0) lies behind the airfoil: at smaller earth x
  // when flying toward +x.
  const station_onset s(wind, {100.0, 300.0}, 3.048, 100.0, east);
  EXPECT_NEAR(s.earth_point({1.0, 0.0}).x, 100.0 - 3.048, 1e-12);
  EXPECT_NEAR(s.earth_point({0.0, 2.0}).y, 300.0 + 2 * 3.048, 1e-12);
  const station_onset sw(wind, {100.0, 300.0}, 3.048, 100.0, west);
  EXPECT_NEAR(sw.earth_point({1.0, 0.0}).x, 100.0 + 3.048, 1e-12);
  EXPECT_NEAR(s.wind_at_center().u, 5.0, 1e-12);
  EXPECT_NEAR(sw.wind_at_center().u, 5.0, 1e-12);
  EXPECT_NEAR(sw.wind_at_center().w, -3.0, 1e-12);
}

TEST(Flight, LinearFieldMatchesTheAnalyticShearOnsetIncludingAttitude) {
  // u_wind = a + b z gives the relative headwind U(n) = U0 + shear n in the
  // path frame; with the attitude applied the same way, it must equal
  // onset_field's linear shear exactly (the frame convention).
  const double a = 2.0, b = -0.01, chord = 3.048, V = 100.0, z_s = 400.0;
  const wind_model wind = linear_field(a, b, 0.0, 0.0);
  const double U0 = (V - a - b * z_s) / V, shear = -b * chord / V;
  for (double al : {0.0, 5.0}) {
    station_options o;
    o.alpha_deg = al;
    const station_onset s(wind, {-250.0, z_s}, chord, V, o);
    const onset_field ref(linear_shear{U0, shear}, std::nullopt, al * deg, 50.0);
    for (vec2 p : {vec2{0, 0}, vec2{1, 0}, vec2{0.5, 0.06}, vec2{-10, 12}, vec2{20, -20}}) {
      EXPECT_NEAR(s.velocity(p).x, ref.velocity(p).x, 1e-13);
      EXPECT_NEAR(s.velocity(p).y, ref.velocity(p).y, 1e-13);
      EXPECT_NEAR(s.vorticity(p), ref.vorticity(p), 1e-8);
    }
  }
}

TEST(Flight, StationVorticityIsTheMirroredEarthVorticity) {
  microburst m = default_microburst();
  const wind_model wind = m;
  const double chord = 3.048, V = 100.0;
  for (int dir : {1, -1})
    for (double al : {0.0, 5.0}) {
      station_options o;
      o.direction = dir;
      o.alpha_deg = al;
      const station_onset s(wind, {-700.0, 228.6}, chord, V, o);
      for (vec2 p : {vec2{0, 0}, vec2{1, 0}, vec2{-15, 10}}) {
        const double ca = std::cos(al * deg), sa = std::sin(al * deg);
        const vec2 e = s.earth_point({p.x * ca + p.y * sa, -p.x * sa + p.y * ca});
        EXPECT_NEAR(s.vorticity(p), -dir * m.slice_vorticity(e.x, e.y) * chord / V, 1e-8);
      }
    }
  // Before the centre, flying toward +x, the outflow is a headwind.
  const station_onset s(wind, {-1000.0, 228.6}, chord, V);
  EXPECT_GT(s.center_velocity().x, 1.0);
  EXPECT_LT(s.center_velocity().y, 0.0);
}

TEST(Flight, FourCornerRuleOnTheSeedSquareEqualsBilinear) {
  // The seed: 10 ft chord, 50 x 50 chord square = one 500 ft cell of the grid,
  // the station at the cell centre, so the square's corners are grid nodes.
  gridded_wind g;
  g.x0 = 0.0;
  g.z0 = 0.0;
  g.dx = g.dz = 500.0 * ft;
  g.nx = 4;
  g.nz = 4;
  for (int k = 0; k < 16; ++k) {
    g.u.push_back(std::sin(0.7 * k) * 8.0);
    g.w.push_back(std::cos(1.3 * k) * 5.0);
  }
  const wind_model wind = g;
  station_options bl, fc;
  fc.rule = interpolation::four_corner;
  for (int dir : {1, -1}) {
    bl.direction = fc.direction = dir;
    const station st{1.5 * g.dx, 1.5 * g.dz};
    const station_onset a(wind, st, 10 * ft, 100.0, bl), b(wind, st, 10 * ft, 100.0, fc);
    for (double x = -25.0; x <= 25.0; x += 2.5)
      for (double y = -25.0; y <= 25.0; y += 3.125) {
        EXPECT_NEAR(a.velocity({x, y}).x, b.velocity({x, y}).x, 1e-13);
        EXPECT_NEAR(a.velocity({x, y}).y, b.velocity({x, y}).y, 1e-13);
      }
  }
}

TEST(Flight, ConstantFieldCrossingGivesTheUniformFlowAnswer) {
  const solve_case base = cambered_joukowski(5.0);
  crossing_options o;
  o.base = base;
  o.x = {-1000.0, 0.0, 1500.0};
  o.altitudes = {250 * ft};
  {
    const crossing_table t = solve_crossing_uniform(constant_field(0.0, 0.0), o);
    const solve_result r = solve(base);
    ASSERT_EQ(t.status, solve_status::ok);
    for (const crossing_row& row : t.rows) {
      ASSERT_EQ(row.status, solve_status::ok) << row.message;
      EXPECT_NEAR(row.cl, r.cl, 1e-12);
      EXPECT_NEAR(row.cl_prime, r.cl, 1e-12);
      EXPECT_NEAR(row.cm_le_prime, r.cm_le, 1e-12);
      EXPECT_NEAR(row.local_speed, 1.0, 1e-15);
    }
  }
  {
    const crossing_table t = solve_crossing_uniform(constant_field(6.0, -4.0), o);
    solve_case c = base;
    const double theta = std::atan2(-4.0, 94.0);
    c.alpha_deg = 5.0 + theta / deg;
    const solve_result r = solve(c);
    const double q2 = (94.0 * 94.0 + 16.0) / 1e4;
    for (const crossing_row& row : t.rows) {
      ASSERT_EQ(row.status, solve_status::ok) << row.message;
      EXPECT_NEAR(row.flow_angle_deg, theta / deg, 1e-12);
      EXPECT_NEAR(row.cl, r.cl, 1e-10);
      EXPECT_NEAR(row.cm_c4, r.cm_c4, 1e-10);
      EXPECT_NEAR(row.cl_prime, q2 * (r.cl * std::cos(theta) + r.cd * std::sin(theta)), 1e-10);
      EXPECT_NEAR(row.wind.u, 6.0, 1e-12);
      EXPECT_NEAR(row.wind.w, -4.0, 1e-12);
    }
  }
}

TEST(Flight, MicroburstCrossingLosesLiftAndPitchesNoseUpPassingTheCentre) {
  const wind_model wind = default_microburst();
  const double R = std::get<microburst>(wind).radius;
  for (double alpha : {0.0, 5.0}) {
    crossing_options o;
    o.base = cambered_joukowski(alpha);
    o.airspeed = 100.0;
    for (int i = -10; i <= 10; ++i) o.x.push_back(250.0 * i);
    o.altitudes = {250 * ft, 750 * ft, 1250 * ft, 1750 * ft};
    int calls = 0;
    o.progress = [&](int done, int total) {
      ++calls;
      EXPECT_EQ(total, 84);
      EXPECT_EQ(done, calls);
    };
    const crossing_table t = solve_crossing_uniform(wind, o);
    ASSERT_EQ(t.status, solve_status::ok) << t.message;
    ASSERT_EQ(t.rows.size(), 84u);
    EXPECT_EQ(calls, 84);
    std::printf("alpha = %.0f deg, V_air = 100 m/s, uniform-centre-wind model\n", alpha);
    std::printf("  alt(ft)    x(m)   u(m/s)   w(m/s)      q  theta(deg)    Cl'     Cm_le'     Cl     Cm_le\n");
    for (std::size_t a = 0; a < o.altitudes.size(); ++a) {
      const crossing_row* row = &t.rows[a * o.x.size()];
      const std::size_t n = o.x.size(), mid = n / 2;
      std::size_t imin = 0;
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(row[i].status, solve_status::ok) << row[i].message;
        EXPECT_TRUE(row[i].converged);
        if (row[i].cl_prime < row[imin].cl_prime) imin = i;
        if (i % 2 == 0)
          std::printf("  %7.0f %7.0f %8.3f %8.3f %6.4f %9.3f %9.4f %9.4f %7.4f %9.4f\n", row[i].altitude / ft,
                      row[i].x, row[i].wind.u, row[i].wind.w, row[i].local_speed, row[i].flow_angle_deg,
                      row[i].cl_prime, row[i].cm_le_prime, row[i].cl, row[i].cm_le);
      }
      const double entry = row[0].cl_prime, exit = row[n - 1].cl_prime, centre = row[mid].cl_prime;
      std::printf("  -> %4.0f ft: Cl' entry %.4f, centre %.4f, exit %.4f, min %.4f at x = %.0f m "
                  "(drop %.1f%% from entry); Cm_le' entry %.4f centre %.4f\n",
                  o.altitudes[a] / ft, entry, centre, exit, row[imin].cl_prime, row[imin].x,
                  100.0 * (entry - row[imin].cl_prime) / entry, row[0].cm_le_prime, row[mid].cm_le_prime);
      // Shape: the lift referenced to V_air drops passing the centre (the
      // downdraft lowers the local angle, the tailwind after the centre the
      // local speed), with its minimum within the downburst core and less lift
      // on exit than on entry; referenced to the local speed, the loss is
      // deepest at the centre, where the moment about the leading edge is
      // most nose-up. (Low down, the 10 m/s tailwind on exit can leave Cl'
      // there below the centre value: that is the tailwind, not a bug.)
      EXPECT_LT(centre, entry);
      EXPECT_LE(std::abs(row[imin].x), R);
      EXPECT_LT(exit, entry);
      EXPECT_GT(row[mid].cm_le_prime, row[0].cm_le_prime);
      std::size_t jmin = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (row[i].cl < row[jmin].cl) jmin = i;
      EXPECT_EQ(jmin, mid);
      EXPECT_GT(row[mid].cm_le, row[0].cm_le);
      EXPECT_GT(row[mid].cm_le, row[n - 1].cm_le);
      EXPECT_LT(row[mid].flow_angle_deg, 0.0);  // downdraft at the centre
      // Symmetric wind: zero outflow at the centre station.
      EXPECT_NEAR(row[mid].wind.u, 0.0, 1e-12);
    }
    // The downdraft grows with altitude here, so does the loss at the centre.
    const std::size_t n = o.x.size(), mid = n / 2;
    for (std::size_t a = 1; a < o.altitudes.size(); ++a)
      EXPECT_LT(t.rows[a * n + mid].cl, t.rows[(a - 1) * n + mid].cl);
  }
}

TEST(Flight, OneFailedStationDoesNotLoseTheOthers) {
  // A 150 m/s tailwind at one column reverses the relative wind there.
  gridded_wind g = constant_field(0.0, 0.0);
  for (int j = 0; j < g.nz; ++j) g.u[static_cast<std::size_t>(j) * g.nx + 6] = 150.0;  // x = 0
  crossing_options o;
  o.base = cambered_joukowski(2.0);
  o.x = {-1000.0, 0.0, 1000.0};
  o.altitudes = {300.0};
  const crossing_table t = solve_crossing_uniform(g, o);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.status, solve_status::ok);
  EXPECT_EQ(t.rows[0].status, solve_status::ok);
  EXPECT_EQ(t.rows[2].status, solve_status::ok);
  EXPECT_EQ(t.rows[1].status, solve_status::bad_input);
  EXPECT_NE(t.rows[1].message.find("alpha_deg"), std::string::npos) << t.rows[1].message;
  EXPECT_NEAR(t.rows[0].cl, t.rows[2].cl, 1e-12);
  // A bad field fails the whole sweep, every row marked with the reason.
  gridded_wind bad = g;
  bad.u.pop_back();
  const crossing_table tb = solve_crossing_uniform(bad, o);
  EXPECT_EQ(tb.status, solve_status::bad_input);
  for (const crossing_row& r : tb.rows) EXPECT_EQ(r.message.rfind("wind_field.u:", 0), 0u);
  // So does an airfoil that cannot be prepared.
  crossing_options ob = o;
  ob.base.panels.lower = 1;
  EXPECT_EQ(solve_crossing_uniform(g, ob).status, solve_status::bad_input);
}

TEST(Flight, CancelStopsBetweenStations) {
  std::atomic<bool> cancel{false};
  crossing_options o;
  o.base = cambered_joukowski(0.0);
  for (int i = 0; i < 8; ++i) o.x.push_back(-1000.0 + 250.0 * i);
  o.altitudes = {100.0};
  o.cancel = &cancel;
  o.progress = [&](int done, int) {
    if (done == 3) cancel = true;
  };
  const crossing_table t = solve_crossing_uniform(default_microburst(), o);
  EXPECT_EQ(t.status, solve_status::canceled);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(t.rows[static_cast<std::size_t>(i)].status, i < 3 ? solve_status::ok : solve_status::canceled);
}

TEST(Flight, LinearCentreModelIsExactForALinearField) {
  // u_wind = a + b z: the station onset is exactly a linear shear (see
  // LinearFieldMatchesTheAnalyticShearOnsetIncludingAttitude).
  const double a = 2.0, b = -0.01, chord = 3.048, V = 100.0, z_s = 400.0;
  const double U0 = (V - a - b * z_s) / V, shear = -b * chord / V;
  crossing_options o;
  o.base = cambered_joukowski(5.0);
  o.model = station_model::linear_center;
  o.x = {-250.0};
  o.altitudes = {z_s};
  const crossing_table t = solve_crossing(linear_field(a, b, 0.0, 0.0), o);
  ASSERT_EQ(t.rows[0].status, solve_status::ok) << t.rows[0].message;
  solve_case c = o.base;
  c.onset = linear_shear{U0, shear};
  c.cp_reference.stagnation_streamline = false;
  c.cp_reference.speed = U0;
  const solve_result r = solve(c);
  ASSERT_EQ(r.status, solve_status::ok);
  EXPECT_NEAR(t.rows[0].cl, r.cl, 1e-8);
  EXPECT_NEAR(t.rows[0].cm_le, r.cm_le, 1e-8);
  EXPECT_NEAR(t.rows[0].cl_prime, U0 * U0 * (r.cl), 1e-8);
  // The uniform model at the same station misses only the shear.
  crossing_options u = o;
  u.model = station_model::uniform_center;
  const crossing_table tu = solve_crossing(linear_field(a, b, 0.0, 0.0), u);
  std::printf("linear field, shear %.5f: Cl with shear %.5f, uniform %.5f\n", shear, t.rows[0].cl, tu.rows[0].cl);
  // The centre must be the leading edge for this model.
  o.base.grid_domain.center = {0.5, 0.0};
  EXPECT_EQ(solve_crossing(linear_field(a, b, 0.0, 0.0), o).rows[0].status, solve_status::bad_input);
}

TEST(Flight, MicroburstShearAddsLittleToTheUniformCentreWind) {
  // Fig. 5.18: with shear (the linear-centre model, which keeps the centre's
  // onset vorticity) against without (the uniform centre wind).
  const wind_model wind = default_microburst();
  crossing_options o;
  o.base = cambered_joukowski(0.0);
  o.base.grid_domain.size = 50.0;
  for (int i = -10; i <= 10; i += 2) o.x.push_back(250.0 * i);
  o.altitudes = {250 * ft, 1750 * ft};
  const crossing_table tu = solve_crossing_uniform(wind, o);
  o.model = station_model::linear_center;
  const crossing_table ts = solve_crossing(wind, o);
  ASSERT_EQ(tu.rows.size(), ts.rows.size());
  double worst = 0.0, drop = 0.0;
  std::printf("  alt(ft)    x(m)  Cl' w/o shear  Cl' with shear   difference\n");
  for (std::size_t k = 0; k < tu.rows.size(); ++k) {
    ASSERT_EQ(ts.rows[k].status, solve_status::ok) << ts.rows[k].message;
    ASSERT_EQ(tu.rows[k].status, solve_status::ok) << tu.rows[k].message;
    const double d = ts.rows[k].cl_prime - tu.rows[k].cl_prime;
    worst = std::max(worst, std::abs(d));
    drop = std::max(drop, tu.rows[k - k % o.x.size()].cl_prime - tu.rows[k].cl_prime);
    std::printf("  %7.0f %7.0f %13.4f %15.4f %12.5f\n", tu.rows[k].altitude / ft, tu.rows[k].x,
                tu.rows[k].cl_prime, ts.rows[k].cl_prime, d);
  }
  std::printf("  max |difference| %.5f against a largest drop of %.4f\n", worst, drop);
  EXPECT_LT(worst, 0.02 * drop);
}
