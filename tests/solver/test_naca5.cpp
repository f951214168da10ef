// NACA 5-digit sections: the mean line and thickness against XFOIL 6.99's own
// NACA 21012 ... 25012 coordinates (its NACA command, saved with SAVE; XFOIL
// has no reflexed lines), the tabulated lines against thin-airfoil theory
// (design lift, zero moment of the reflexed lines), the zero-lift angle of
// 23012, and the inviscid Cl of the same points solved by shearfoil and by
// XFOIL as a live peer, held to the agreement the 4-digit 2412 shows.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "shearfoil/solver/geometry.hpp"
#include "shearfoil/solver/solve.hpp"
#include "support/xfoil/xfoil_peer.hpp"

namespace {

using namespace shearfoil::solver;
namespace fs = std::filesystem;
constexpr double deg = std::numbers::pi / 180.0;

naca5 naca5_of(const std::string& code) {
  naca5 n;
  n.design_lift = code[0] - '0';
  n.camber_position = code[1] - '0';
  n.reflexed = code[2] == '1';
  n.thickness = std::stoi(code.substr(3)) / 100.0;
  return n;
}

// XFOIL's "NACA <code>" buffer airfoil, as SAVE writes it (name line, then x y).
std::vector<vec2> xfoil_naca(const std::string& code) {
  const std::string exe = shearfoil::test::xfoil_executable();
  if (exe.empty()) throw std::runtime_error("xfoil not found");
  const fs::path dir =
      fs::temp_directory_path() / ("shearfoil-naca5-" + std::to_string(::getpid()) + "-" + code);
  fs::create_directories(dir);
  const std::string script = "NACA " + code + "\nSAVE naca.dat\n\nQUIT\n";
  { std::ofstream(dir / "in.txt") << script; }
  const std::string cmd = "cd '" + dir.string() + "' && '" + exe + "' < in.txt > out.txt 2>&1";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("xfoil failed");
  std::ifstream in(dir / "naca.dat");
  std::string name;
  std::getline(in, name);
  std::vector<vec2> points;
  double x, y;
  while (in >> x >> y) points.push_back({x, y});
  fs::remove_all(dir);
  return points;
}

// XFOIL's NACA command (naca.f) builds the 5-digit sections of the standard
// 210..250 lines (it has no reflexed ones) from the same tabulated m and k1,
// with the thickness added vertically, y = y_c(x) +- y_t(x), and SAVE writes
// the section re-paneled on its spline. Every saved point lies on
// y_c(x) +- y_t(x) of our mean line and thickness to the 7 digits XFOIL
// prints (the two points ahead of x = 1e-4, where the vertical construction's
// slope is unbounded, are left out).
TEST(Naca5, MeanLineAndThicknessEqualXfoilsCoordinates) {
  for (const std::string code : {"21012", "22012", "23012", "23015", "24012", "25012", "23021"}) {
    const std::vector<vec2> p = xfoil_naca(code);
    ASSERT_GT(p.size(), 100u) << code;
    std::size_t le = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i].x < p[le].x) le = i;
    const naca5 a = naca5_of(code);
    double worst = 0;
    int compared = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i].x < 1e-4) continue;
      const double side = i <= le ? 1.0 : -1.0;
      worst =
          std::max(worst, std::abs(p[i].y - (naca5_camber(a, p[i].x) + side * naca5_thickness(a, p[i].x))));
      ++compared;
    }
    std::printf("%s: %d of %zu XFOIL points, max |y - (y_c +- y_t)| %.2e\n", code.c_str(), compared, p.size(),
                worst);
    EXPECT_GT(compared, 150) << code;
    EXPECT_LT(worst, 1e-6) << code;
  }
}

// Thin-airfoil theory on each tabulated line (Fourier coefficients of the
// slope by the midpoint rule, independent of naca5_zero_lift_angle): the
// ideal lift coefficient pi A1 is the design value 0.15 L that the first digit
// names (within the rounding of the tabulated k1: 0.308 for 210), and the
// reflexed lines have the zero moment about the quarter chord they were
// designed for, (pi/4)(A2 - A1) = 0 within 0.0015, where the standard 230 line
// has -0.0128.
TEST(Naca5, TabulatedLinesGiveTheirDesignLiftAndReflexedLinesNoMoment) {
  auto fourier = [](const naca5& a, int n) {
    const int k = 20000;
    double sum = 0;
    for (int i = 0; i < k; ++i) {
      const double t = (i + 0.5) * std::numbers::pi / k;
      sum += naca5_camber_slope(a, 0.5 * (1 - std::cos(t))) * std::cos(n * t);
    }
    return 2.0 / k * sum;  // (2/pi) int_0^pi ... dt
  };
  for (const std::string code :
       {"21012", "22012", "23012", "24012", "25012", "22112", "23112", "24112", "25112", "43012", "63112"}) {
    const naca5 a = naca5_of(code);
    const double design = 0.15 * a.design_lift, ideal = std::numbers::pi * fourier(a, 1);
    const double cm_c4 = std::numbers::pi / 4 * (fourier(a, 2) - fourier(a, 1));
    std::printf("%s: ideal Cl %.4f (design %.2f), thin-airfoil Cm_c/4 %+.5f\n", code.c_str(), ideal, design,
                cm_c4);
    EXPECT_NEAR(ideal, design, 0.03 * design) << code;
    if (a.reflexed) {
      EXPECT_LT(std::abs(cm_c4), 0.0015 * a.design_lift / 2) << code;
    }
  }
  EXPECT_NEAR(std::numbers::pi / 4 * (fourier(naca5_of("23012"), 2) - fourier(naca5_of("23012"), 1)), -0.0128,
              0.0005);
}

// The tabulated constants make y_c continuous with a continuous slope at m,
// and the mean line end at (0, 0) and (1, 0).
TEST(Naca5, MeanLinesAreSmoothAndEndOnTheChord) {
  for (const std::string code :
       {"21012", "22012", "23012", "24012", "25012", "22112", "23112", "24112", "25112"}) {
    const naca5 a = naca5_of(code);
    naca5_constants k;
    ASSERT_EQ(naca5_mean_line(a, k), "") << code;
    EXPECT_NEAR(naca5_camber(a, 0.0), 0.0, 1e-15) << code;
    EXPECT_NEAR(naca5_camber(a, 1.0), 0.0, 1e-15) << code;
    const double h = 1e-9;
    EXPECT_NEAR(naca5_camber(a, k.m - h), naca5_camber(a, k.m + h), 1e-8) << code;
    EXPECT_NEAR(naca5_camber_slope(a, k.m - h), naca5_camber_slope(a, k.m + h), 1e-6) << code;
    // The slope is the derivative of y_c (central differences).
    for (double x : {0.03, 0.1, 0.3, 0.6, 0.9}) {
      const double d = 1e-6;
      EXPECT_NEAR(naca5_camber_slope(a, x), (naca5_camber(a, x + d) - naca5_camber(a, x - d)) / (2 * d), 1e-7)
          << code << " x " << x;
    }
  }
  naca5_constants k;
  EXPECT_NE(naca5_mean_line(naca5_of("21112"), k), "");  // no reflexed line at P = 1
  EXPECT_NE(naca5_mean_line(naca5_of("26012"), k), "");
  EXPECT_NE(naca5_mean_line(naca5_of("03012"), k), "");
}

// Zero lift: the panel solution's Cl crosses zero at the inviscid zero-lift
// angle, which XFOIL (inviscid, the same points) gives independently; Abbott
// & von Doenhoff's measured -1.2 deg includes the boundary layer, so it is
// printed, not asserted. The thin-airfoil angle of the 230 mean line alone,
// -1.094 deg, equals an independent integral on dense samples.
TEST(Naca5, ZeroLiftAngleOf23012EqualsXfoilsInviscidOne) {
  const naca5 a = naca5_of("23012");
  std::vector<double> x, yc;
  for (int i = 0; i <= 8000; ++i) {
    const double xi = 0.5 * (1.0 - std::cos(std::numbers::pi * i / 8000));
    x.push_back(xi);
    yc.push_back(naca5_camber(a, xi));
  }
  const double thin = naca5_zero_lift_angle(a) / deg;
  EXPECT_NEAR(thin, thin_airfoil_zero_lift_angle(x, yc) / deg, 1e-5);
  EXPECT_NEAR(thin, -1.094, 0.001);  // the mean line alone; the thickness adds about -0.11 deg
  solve_case c;
  c.shape = a;
  c.panels.upper = c.panels.lower = 100;
  c.alpha_deg = -2.0;
  const double cl_m2 = solve(c).cl;
  c.alpha_deg = 0.0;
  const double cl_0 = solve(c).cl;
  const double panel_zero = -2.0 * cl_0 / (cl_0 - cl_m2);  // linear: Cl is linear in alpha
  shearfoil::test::xfoil_request q;
  const solve_result base = solve(c);
  for (auto it = base.nodes.rbegin(); it != base.nodes.rend(); ++it) q.points.push_back({it->x, it->y});
  q.viscous = false;
  q.alphas_deg = {-2.0, 0.0};
  const auto peer = shearfoil::test::run_xfoil(q);
  ASSERT_EQ(peer.size(), 2u);
  const auto& [p0, p1] = std::pair(peer[0].alpha < peer[1].alpha ? peer[0] : peer[1],
                                   peer[0].alpha < peer[1].alpha ? peer[1] : peer[0]);
  const double xfoil_zero = p0.alpha - p0.cl * (p1.alpha - p0.alpha) / (p1.cl - p0.cl);
  std::printf("23012 zero-lift angle: thin airfoil %.4f deg, panel method %.4f deg, XFOIL inviscid %.4f deg, "
              "measured (Abbott) -1.2 deg\n",
              thin, panel_zero, xfoil_zero);
  EXPECT_NEAR(panel_zero, xfoil_zero, 0.05);
}

// The same points (shearfoil's 200-panel nodes, Selig order) solved by both
// programs, inviscid; XFOIL re-panels them (160 nodes). The 5-digit sections
// agree with XFOIL as well as the 4-digit 2412 does.
TEST(Naca5, InviscidClAgreesWithXfoilAsNaca4Does) {
  const std::vector<double> alphas{-4, 0, 4, 8};
  auto worst_difference = [&](const airfoil& shape, const char* name) {
    solve_case c;
    c.shape = shape;
    c.panels.upper = c.panels.lower = 100;
    const solve_result base = solve(c);
    shearfoil::test::xfoil_request q;
    for (auto it = base.nodes.rbegin(); it != base.nodes.rend(); ++it) q.points.push_back({it->x, it->y});
    q.viscous = false;
    q.alphas_deg = alphas;
    const auto peer = shearfoil::test::run_xfoil(q);
    EXPECT_EQ(peer.size(), alphas.size()) << name;
    double worst = 0;
    for (const auto& p : peer) {
      c.alpha_deg = p.alpha;
      const double cl = solve(c).cl;
      std::printf("%s alpha %+5.1f  Cl %.5f  XFOIL %.5f  (%+.3f%%)\n", name, p.alpha, cl, p.cl,
                  100 * (cl / p.cl - 1));
      worst = std::max(worst, std::abs(cl - p.cl));
    }
    return worst;
  };
  naca4 n2412;
  n2412.camber = 0.02;
  n2412.camber_position = 0.4;
  n2412.thickness = 0.12;
  const double four = worst_difference(n2412, "2412");
  const double five = worst_difference(naca5_of("23012"), "23012");
  const double reflexed = worst_difference(naca5_of("23112"), "23112");
  std::printf("max |Cl - XFOIL|: 2412 %.5f, 23012 %.5f, 23112 %.5f\n", four, five, reflexed);
  EXPECT_LE(five, 1.25 * four);
  EXPECT_LE(reflexed, 1.25 * four);
}

}  // namespace
