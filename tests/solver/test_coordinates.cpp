// User coordinates against the built-in sections they describe. A NACA
// 4-digit section written here from the published formulas (not with the
// solver's own functions) and a Joukowski section taken from the exact
// conformal map (tests/support), given as Selig-ordered points, must be
// re-paneled into the same airfoil as the built-in section: the same Cl, Cm
// and zero-lift angle at 100, 200 and 400 panels, and a Cp without the
// panel-to-panel oscillation a badly placed leading edge causes. The file's
// frame is kept (no rotation), so a rotated file is the same section at
// another angle of attack, and a scaled or shifted file is the same section.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "shearfoil/solver.hpp"
#include "shearfoil/solver/geometry.hpp"
#include "support/joukowski_exact.hpp"

namespace {

using namespace shearfoil::solver;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

// NACA 4-digit section (Abbott & von Doenhoff, sec. 6.4): half thickness with
// quartic coefficient c4 (-0.1015 published, open trailing edge; -0.1036
// closed), mean line of camber m at p, thickness laid off normal to the mean
// line. Selig order, per_side points on each surface at cosine-spaced x, as
// the usual .dat files are written.
// ramp_closed: the half thickness minus x times its value at x = 1 (how the
// built-in standard_closed section closes the -0.1015 trailing-edge gap).
std::vector<vec2> naca4_points(double m, double p, double t, double c4, int per_side, bool ramp_closed = false) {
  auto half_thickness = [&](double x) {
    return t / 0.2 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x + c4 * x * x * x * x);
  };
  auto point = [&](double x, bool upper) {
    const double yt = half_thickness(x) - (ramp_closed ? x * half_thickness(1.0) : 0.0);
    double yc = 0.0, slope = 0.0;
    if (m > 0.0) {
      yc = x <= p ? m / (p * p) * (2 * p * x - x * x) : m / ((1 - p) * (1 - p)) * (1 - 2 * p + 2 * p * x - x * x);
      slope = x <= p ? 2 * m / (p * p) * (p - x) : 2 * m / ((1 - p) * (1 - p)) * (p - x);
    }
    const double th = std::atan(slope), sign = upper ? 1.0 : -1.0;
    return vec2{x - sign * yt * std::sin(th), yc + sign * yt * std::cos(th)};
  };
  std::vector<vec2> pts;
  for (int k = per_side; k >= 0; --k) pts.push_back(point(0.5 * (1 - std::cos(pi * k / per_side)), true));
  for (int k = 1; k <= per_side; ++k) pts.push_back(point(0.5 * (1 - std::cos(pi * k / per_side)), false));
  return pts;
}

// Joukowski section from the exact map, normalised (leading edge x = 0,
// trailing edge (1, 0)), in Selig order at equal circle-angle steps.
std::vector<vec2> joukowski_points(double xz, double yz, double a, int per_side) {
  const shearfoil::testing::JoukowskiExact ex(xz, yz, a);
  std::vector<vec2> pts;
  for (int k = 0; k <= 2 * per_side; ++k) {
    const auto q = ex.surface(ex.thetaTE() + pi * k / per_side);
    pts.push_back({q.x, q.y});
  }
  pts.front() = pts.back() = {1.0, 0.0};
  return pts;
}

solve_result solve_shape(const airfoil& shape, int panels, double alpha_deg) {
  solve_case c;
  c.shape = shape;
  c.panels = {panels / 2, panels / 2, 0.6};
  c.alpha_deg = alpha_deg;
  solve_result r = solve(c);
  EXPECT_EQ(r.status, solve_status::ok) << r.message;
  return r;
}

// Compares an imported section with its built-in form at 100, 200 and 400
// panels: Cl relative, Cm absolute, zero-lift angle in degrees.
void expect_same_section(const airfoil& built_in, const coordinates& imported, double alpha_deg, double cl_rel,
                         double cm_abs, double alpha0_deg) {
  for (int n : {100, 200, 400}) {
    const solve_result b = solve_shape(built_in, n, alpha_deg), i = solve_shape(imported, n, alpha_deg);
    EXPECT_NEAR(i.cl / b.cl - 1.0, 0.0, cl_rel) << n << " panels: Cl " << i.cl << " vs " << b.cl;
    EXPECT_NEAR(i.cm_c4, b.cm_c4, cm_abs) << n << " panels";
    EXPECT_NEAR(i.cm_le, b.cm_le, cm_abs) << n << " panels";
    EXPECT_NEAR(i.zero_lift_angle_deg, b.zero_lift_angle_deg, alpha0_deg) << n << " panels";
  }
}

// Largest |Cp[i+1] - 2 Cp[i] + Cp[i-1]| along one surface (leading edge to
// trailing edge, the last `skip_te` panels left out), over the Cp range of the
// whole airfoil.
double second_difference(const std::vector<double>& cp, double range, int skip_te) {
  double worst = 0.0;
  for (std::size_t i = 1; i + 1 + skip_te < cp.size(); ++i)
    worst = std::max(worst, std::abs(cp[i + 1] - 2.0 * cp[i] + cp[i - 1]));
  return worst / range;
}

TEST(CoordinatesNaca, Naca2412ClosedMatchesBuiltIn) {
  // Measured: Cl within 0.054 %, Cm within 1e-4, zero-lift angle within
  // 0.0013 deg, for files of 35 and 80 points a side.
  const naca4 built_in{0.02, 0.4, 0.12, naca_trailing_edge::closed_form};
  for (int per_side : {35, 80})
    expect_same_section(built_in, coordinates{naca4_points(0.02, 0.4, 0.12, -0.1036, per_side)}, 4.0, 1e-3, 3e-4, 0.004);
}

TEST(CoordinatesNaca, Naca2412StandardClosedFileMatchesBuiltIn) {
  // The published -0.1015 section with its 0.0025 trailing-edge gap closed the
  // way the built-in standard_closed section closes it (half thickness minus
  // x times its value at x = 1), written as a file.
  const naca4 built_in{0.02, 0.4, 0.12, naca_trailing_edge::standard_closed};
  expect_same_section(built_in, coordinates{naca4_points(0.02, 0.4, 0.12, -0.1015, 80, true)}, 4.0, 1e-3, 3e-4, 0.004);
}

TEST(CoordinatesNaca, Naca0012MatchesBuiltIn) {
  // A symmetric section's leading edge is its nose: the same nodes as built in.
  const naca4 built_in{0.0, 0.0, 0.12, naca_trailing_edge::closed_form};
  expect_same_section(built_in, coordinates{naca4_points(0.0, 0.0, 0.12, -0.1036, 80)}, 4.0, 1e-5, 1e-6, 1e-9);
}

TEST(CoordinatesNaca, ZeroLiftAngleOfMeanLineAcrossCambers) {
  // The mean line rebuilt from the surfaces gives the closed-form thin-airfoil
  // angle of the NACA mean line (measured within 0.002 deg up to 6 % camber).
  for (const double m : {0.01, 0.02, 0.04, 0.06})
    for (const double p : {0.3, 0.4, 0.5}) {
      const naca4 n{m, p, 0.12, naca_trailing_edge::closed_form};
      const auto a = make_airfoil(coordinates{naca4_points(m, p, 0.12, -0.1036, 80)}, 50, 50);
      EXPECT_NEAR(a.zero_lift_angle / deg, naca4_zero_lift_angle(n) / deg, 0.004) << m << " " << p;
    }
}

TEST(CoordinatesNaca, Naca2412CpIsSmooth) {
  // Before the fix the first upper-surface values at 200 panels were -3.6,
  // 0.46, -0.39: second differences of 0.84 to 1.1 times the whole Cp range
  // at 100-400 panels. Measured now: at most 0.16 (the built-in section: 0.26
  // at 100 panels, where the suction peak spans a few panels). The trailing
  // edge's last panels are left out: they are the panel system's concern.
  const coordinates file{naca4_points(0.02, 0.4, 0.12, -0.1036, 80)};
  for (int n : {100, 200, 400})
    for (double alpha : {0.0, 4.0, 8.0}) {
      const solve_result r = solve_shape(file, n, alpha);
      const auto [lo, hi] = std::minmax_element(r.cp.begin(), r.cp.end());
      const double range = *hi - *lo;
      EXPECT_LT(second_difference(r.upper.cp, range, 3), 0.2) << n << " panels, alpha " << alpha;
      EXPECT_LT(second_difference(r.lower.cp, range, 3), 0.2) << n << " panels, alpha " << alpha;
    }
}

TEST(CoordinatesJoukowski, SymmetricMatchesBuiltIn) {
  // The seed's symmetric Joukowski section (cusped trailing edge), given by
  // 81 points a side from the exact map. Cm within 1e-4 of the built-in
  // section; Cl against the exact value, since the built-in section (circle
  // paneling) is now within 2e-4 of it at 100 panels and the two panelings'
  // own discretisation errors no longer cancel: imported -3.6e-4 / -2.0e-4 /
  // -1.2e-4 at 100 / 200 / 400 panels (built-in +2.1e-4 / +6.3e-5 / +8.5e-6).
  const joukowski built_in{{-0.092376, 0.0}, 1.092376};
  const coordinates imported{joukowski_points(-0.092376, 0.0, 1.092376, 80)};
  expect_same_section(built_in, imported, 4.0, 6e-4, 1e-4, 1e-9);  // Cl: the two errors above, added
  const double exact = shearfoil::testing::JoukowskiExact(-0.092376, 0.0, 1.092376).cl(4.0 * pi / 180.0);
  double prev = INFINITY;
  for (int n : {100, 200, 400}) {
    const double e = std::abs(solve_shape(imported, n, 4.0).cl / exact - 1.0);
    EXPECT_LT(e, 4e-4) << n << " panels";
    EXPECT_LT(e, prev) << n << " panels";
    prev = e;
  }
}

TEST(CoordinatesJoukowski, CamberedShapeAndZeroLiftAngle) {
  // The cambered seed section (-0.05, 0.05, 0.5): the re-paneled nodes lie on
  // the exact contour (within the cubic spline's interpolation error through
  // 81 points a side, largest at the cusp: 1.3e-5 chord), and the thin-airfoil zero-lift angle of the rebuilt
  // mean line is within thin-airfoil accuracy of the exact -beta (measured
  // -5.762 against -5.739 deg; the built-in section uses the exact value).
  const shearfoil::testing::JoukowskiExact ex(-0.05, 0.05, 0.5);
  const auto a = make_airfoil(coordinates{joukowski_points(-0.05, 0.05, 0.5, 80)}, 100, 100);
  for (const vec2& p : a.nodes) {
    const auto q = ex.surface(ex.thetaNearest({p.x, p.y}));
    EXPECT_LT(std::hypot(p.x - q.x, p.y - q.y), 2e-5) << p.x << " " << p.y;
  }
  EXPECT_NEAR(a.zero_lift_angle, ex.zeroLiftAlpha(), 0.03 * deg);
}

TEST(CoordinatesFrame, RotatedFileIsTheSameSectionAtAnotherAngle) {
  // The file's axes are kept: the section turned nose-up by 3 deg in the file
  // is the section at 3 deg more incidence, with the same zero-lift line.
  const std::vector<vec2> pts = naca4_points(0.02, 0.4, 0.12, -0.1036, 80);
  const double t = 3.0 * deg;
  std::vector<vec2> turned;
  for (const vec2& p : pts)  // clockwise about the trailing edge: nose up
    turned.push_back({1.0 + (p.x - 1.0) * std::cos(t) + p.y * std::sin(t), -(p.x - 1.0) * std::sin(t) + p.y * std::cos(t)});
  for (int n : {100, 400}) {
    const solve_result r0 = solve_shape(coordinates{pts}, n, 5.0), r1 = solve_shape(coordinates{turned}, n, 2.0);
    EXPECT_NEAR(r1.cl, r0.cl, 1e-9 * std::abs(r0.cl)) << n;
    EXPECT_NEAR(r1.zero_lift_angle_deg, r0.zero_lift_angle_deg - 3.0, 1e-6) << n;
  }
}

TEST(CoordinatesFrame, ScaledAndShiftedFileIsTheSameSection) {
  // Millimetres from an arbitrary origin: the chord becomes the unit length
  // and the trailing edge goes to (1, 0).
  const std::vector<vec2> pts = naca4_points(0.02, 0.4, 0.12, -0.1036, 80);
  std::vector<vec2> mm;
  for (const vec2& p : pts) mm.push_back({250.0 + 120.0 * p.x, -40.0 + 120.0 * p.y});
  const solve_result r0 = solve_shape(coordinates{pts}, 200, 4.0), r1 = solve_shape(coordinates{mm}, 200, 4.0);
  EXPECT_NEAR(r1.cl, r0.cl, 1e-9);
  EXPECT_NEAR(r1.cm_c4, r0.cm_c4, 1e-9);
  EXPECT_NEAR(r1.zero_lift_angle_deg, r0.zero_lift_angle_deg, 1e-9);
  ASSERT_EQ(r1.nodes.size(), r0.nodes.size());
  for (std::size_t k = 0; k < r0.nodes.size(); ++k) {  // to the leading-edge search's tolerance
    EXPECT_NEAR(r1.nodes[k].x, r0.nodes[k].x, 1e-7);
    EXPECT_NEAR(r1.nodes[k].y, r0.nodes[k].y, 1e-7);
  }
}

}  // namespace
