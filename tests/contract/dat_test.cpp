// parse_dat: Selig and Lednicer .dat text to points in Selig order, and errors
// that name the line; a NACA 2412 written as .dat text, both ways, solves as
// the built-in section does.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "contract/cases.hpp"
#include "contract/case_json.hpp"
#include "contract/dat_file.hpp"
#include "contract/run_case.hpp"

namespace shearfoil::contract_test {
namespace {

using contract::parse_dat;
using ::testing::HasSubstr;

// NACA 2412 with the closed trailing edge (quartic coefficient -0.1036), from
// the published formulas, per_side points a surface at cosine-spaced x, each
// surface leading edge -> trailing edge, six decimals as .dat files are
// written. Upper y on .first, lower on .second.
struct naca_surfaces {
  std::vector<std::pair<double, double>> upper, lower;
};
naca_surfaces naca2412(int per_side) {
  const double m = 0.02, p = 0.4, t = 0.12;
  naca_surfaces s;
  for (int k = 0; k <= per_side; ++k) {
    const double x = 0.5 * (1 - std::cos(std::numbers::pi * k / per_side));
    const double yt = t / 0.2 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
    const double yc = x <= p ? m / (p * p) * (2 * p * x - x * x) : m / ((1 - p) * (1 - p)) * (1 - 2 * p + 2 * p * x - x * x);
    const double th = std::atan(x <= p ? 2 * m / (p * p) * (p - x) : 2 * m / ((1 - p) * (1 - p)) * (p - x));
    s.upper.push_back({x - yt * std::sin(th), yc + yt * std::cos(th)});
    s.lower.push_back({x + yt * std::sin(th), yc - yt * std::cos(th)});
  }
  return s;
}
std::string dat_line(const std::pair<double, double>& q) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%9.6f %9.6f\n", q.first, q.second);
  return buf;
}
std::string selig_2412(int per_side) {
  const naca_surfaces s = naca2412(per_side);
  std::string text = "NACA 2412\n";
  for (auto it = s.upper.rbegin(); it != s.upper.rend(); ++it) text += dat_line(*it);
  for (std::size_t k = 1; k < s.lower.size(); ++k) text += dat_line(s.lower[k]);
  return text;
}
std::string lednicer_2412(int per_side) {
  const naca_surfaces s = naca2412(per_side);
  std::string text = "NACA 2412\n" + std::to_string(per_side + 1) + ". " + std::to_string(per_side + 1) + ".\n\n";
  for (const auto& q : s.upper) text += dat_line(q);
  text += "\n";
  for (const auto& q : s.lower) text += dat_line(q);
  return text;
}

// One single case through parse_case and run_case: Cl, Cm about c/4, and the
// zero-lift angle of the result document.
struct coefficients {
  double cl = 0, cm = 0, alpha0 = 0;
};
coefficients run(const json& airfoil, int panels) {
  const json doc = {{"airfoil", airfoil}, {"panels", panels}, {"alpha_deg", 4}, {"onset", {{"type", "uniform"}}}};
  const contract::parsed_case p = contract::parse_case(doc);
  EXPECT_TRUE(p.errors.empty()) << doc.dump();
  const contract::run_outcome out = contract::run_case(p);
  EXPECT_EQ(out.status, solver::solve_status::ok) << out.message;
  return {out.result.at("cl").get<double>(), out.result.at("cm_c4").get<double>(),
          out.result.at("zero_lift_angle_deg").get<double>()};
}

TEST(Dat, SeligWithName) {
  auto d = parse_dat(small_selig_dat());
  ASSERT_EQ(d.error, "");
  EXPECT_FALSE(d.lednicer);
  EXPECT_EQ(d.name, "small test section");
  ASSERT_EQ(d.points.size(), 11u);
  EXPECT_DOUBLE_EQ(d.points.front().x, 1.0);
  EXPECT_DOUBLE_EQ(d.points[1].y, 0.03);
  EXPECT_DOUBLE_EQ(d.points[5].x, 0.0);
  EXPECT_DOUBLE_EQ(d.points[6].y, -0.045);
  EXPECT_DOUBLE_EQ(d.points.back().x, 1.0);
}

TEST(Dat, SeligWithoutNameCrlfCommentsAndCommas) {
  auto d = parse_dat("# a comment\r\n1.0000000e+00  1.2600000E-03\r\n\t0.5,0.05\r\n\r\n0 0\r\n0.5 -0.05\r\n+1.0 -0.00126\r\n");
  ASSERT_EQ(d.error, "");
  EXPECT_EQ(d.name, "");
  ASSERT_EQ(d.points.size(), 5u);
  EXPECT_DOUBLE_EQ(d.points[0].y, 0.00126);
  EXPECT_DOUBLE_EQ(d.points[1].x, 0.5);
  EXPECT_DOUBLE_EQ(d.points[4].x, 1.0);
}

TEST(Dat, NumericNameLineIsAName) {
  auto d = parse_dat("0012\n1 0\n0 0.1\n0 -0.1\n1 0\n");
  ASSERT_EQ(d.error, "");
  EXPECT_EQ(d.name, "0012");
  EXPECT_EQ(d.points.size(), 4u);
}

// Lednicer's two surfaces, each leading edge -> trailing edge, become one
// Selig list: upper reversed (trailing edge -> leading edge), then lower; the
// shared leading-edge point appears once.
TEST(Dat, LednicerToSelig) {
  auto led = parse_dat(small_lednicer_dat());
  auto sel = parse_dat(small_selig_dat());
  ASSERT_EQ(led.error, "");
  EXPECT_TRUE(led.lednicer);
  EXPECT_EQ(led.name, "small test section (Lednicer)");
  ASSERT_EQ(led.points.size(), sel.points.size());
  for (std::size_t i = 0; i < sel.points.size(); ++i) {
    EXPECT_DOUBLE_EQ(led.points[i].x, sel.points[i].x) << i;
    EXPECT_DOUBLE_EQ(led.points[i].y, sel.points[i].y) << i;
  }
}

TEST(Dat, LednicerWithoutSharedLeadingEdge) {
  auto d = parse_dat("NACA X\n3. 3.\n\n0 0.001\n0.5 0.05\n1 0\n\n0 -0.001\n0.5 -0.05\n1 0\n");
  ASSERT_EQ(d.error, "");
  ASSERT_EQ(d.points.size(), 6u);
  EXPECT_DOUBLE_EQ(d.points[0].x, 1);
  EXPECT_DOUBLE_EQ(d.points[2].y, 0.001);
  EXPECT_DOUBLE_EQ(d.points[3].y, -0.001);
  EXPECT_DOUBLE_EQ(d.points[5].x, 1);
}

TEST(Dat, ErrorsNameTheLine) {
  auto d = parse_dat("name\n1 0\n0.5 0.1\n\n0 0\n0.5 -0.1\nabc def\n1 0\n");
  EXPECT_THAT(d.error, HasSubstr("line 7: expected two numbers"));
  EXPECT_THAT(d.error, HasSubstr("abc def"));
  EXPECT_TRUE(d.points.empty());

  EXPECT_THAT(parse_dat("name\n1 0\n0.5\n").error, HasSubstr("line 3: expected two numbers"));
  EXPECT_THAT(parse_dat("name\n1 0 0\n").error, HasSubstr("line 2: expected two numbers"));
  EXPECT_THAT(parse_dat("1 0\nnan 0\n").error, HasSubstr("line 2: expected two finite numbers"));
  EXPECT_THAT(parse_dat("1 0\n0 inf\n").error, HasSubstr("line 2: expected two finite numbers"));
  EXPECT_THAT(parse_dat("").error, HasSubstr("no coordinates"));
  EXPECT_THAT(parse_dat("\n  \n# only comments\n").error, HasSubstr("no coordinates"));
  EXPECT_THAT(parse_dat("just a name\n").error, HasSubstr("line 1: no coordinates after the name line"));
}

TEST(Dat, LednicerCountErrors) {
  EXPECT_THAT(parse_dat("N\n3. 3.\n0 0\n0.5 0.05\n1 0\n0 0\n0.5 -0.05\n").error,
              HasSubstr("line 7: file ends after 2 of the 3 lower-surface points"));
  EXPECT_THAT(parse_dat("N\n3. 3.\n0 0\n0.5 0.05\n1 0\n0 0\n0.5 -0.05\n1 0\n1 1\n").error,
              HasSubstr("line 9: unexpected line after the 3 lower-surface points"));
  EXPECT_THAT(parse_dat("N\n3. 3.\n0 0\nx y\n").error, HasSubstr("line 4: expected two numbers"));
  EXPECT_THAT(parse_dat("N\n9000. 3.\n").error, HasSubstr("line 2: point counts must be at most 5000"));
}

TEST(Dat, AtMost5000Points) {
  std::string text = "big\n";
  for (int i = 0; i < 5001; ++i) text += "0.5 0.01\n";
  EXPECT_THAT(parse_dat(text).error, HasSubstr("line 5002: more than 5000 points"));
}

TEST(Dat, MessagesStayOnOneLine) {
  auto d = parse_dat("name\n1 0\n\x01\x02\x1b[31m 0\n");
  EXPECT_EQ(d.error.find('\n'), std::string::npos);
  EXPECT_EQ(d.error.find('\x1b'), std::string::npos);
}

// The same section as a Selig and as a Lednicer file, against the built-in
// naca4 "2412" closed_form: Cl within 0.1 %, Cm within 3e-4, zero-lift angle
// within 0.004 deg at 100, 200 and 400 panels (measured with the solver's own
// test of points: 0.054 %, 1e-4, 0.0013 deg). Before the importer kept the
// file's frame, Cl was 1.9 % low at every panel count.
TEST(DatImport, Naca2412SeligAndLednicerSolveAsBuiltIn) {
  const json built_in = {{"type", "naca4"}, {"code", "2412"}, {"trailing_edge", "closed_form"}};
  const json selig = {{"type", "coordinates"}, {"dat", selig_2412(80)}};
  const json lednicer = {{"type", "coordinates"}, {"dat", lednicer_2412(80)}};
  ASSERT_TRUE(parse_dat(lednicer_2412(80)).lednicer);
  for (int panels : {100, 200, 400}) {
    const coefficients b = run(built_in, panels);
    for (const json& file : {selig, lednicer}) {
      const coefficients i = run(file, panels);
      EXPECT_NEAR(i.cl / b.cl - 1.0, 0.0, 1e-3) << panels << " panels: " << i.cl << " vs " << b.cl;
      EXPECT_NEAR(i.cm, b.cm, 3e-4) << panels << " panels";
      EXPECT_NEAR(i.alpha0, b.alpha0, 0.004) << panels << " panels";
    }
  }
}

}  // namespace
}  // namespace shearfoil::contract_test
