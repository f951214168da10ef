// parse_dat: Selig and Lednicer .dat text to points in Selig order, and errors
// that name the line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "contract/cases.hpp"
#include "contract/dat_file.hpp"

namespace shearfoil::contract_test {
namespace {

using contract::parse_dat;
using ::testing::HasSubstr;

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

}  // namespace
}  // namespace shearfoil::contract_test
