// The viscous contract: the case's "viscous" object (defaults, ranges, errors
// naming the field), the result's "viscous" object against
// schema/result.schema.json, its CSV, and a separated case saying so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/run_case.hpp"
#include "contract/schema_check.hpp"
#include "contract/viscous_json.hpp"

namespace shearfoil::contract_test {
namespace {

using contract::check_against_schema;

json viscous_case(const std::string& viscous) {
  json c = minimal_case();
  c["panels"] = 160;
  c["alpha_deg"] = 2;
  c["viscous"] = json::parse(viscous);
  return c;
}

TEST(viscous_case, defaults_and_conversion) {
  const contract::parsed_case p = contract::parse_case(viscous_case(R"({"reynolds": 1e6})"));
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  ASSERT_TRUE(p.value->viscous);
  EXPECT_EQ(p.value->viscous->reynolds, 1e6);
  EXPECT_EQ(p.value->viscous->ncrit, 9.0);
  EXPECT_FALSE(p.value->viscous->xtr_upper);
  EXPECT_EQ(p.value->viscous->coupling, solver::viscous_coupling::displacement);
  EXPECT_EQ(p.normalized.at("viscous").at("ncrit"), 9);
  const contract::parsed_case q = contract::parse_case(
      viscous_case(R"({"reynolds": 3e6, "ncrit": 5, "xtr_upper": 0.1, "xtr_lower": 0.4, "coupling": "none"})"));
  ASSERT_TRUE(q.errors.empty()) << describe(q.errors);
  EXPECT_EQ(q.value->viscous->ncrit, 5.0);
  EXPECT_EQ(*q.value->viscous->xtr_upper, 0.1);
  EXPECT_EQ(*q.value->viscous->xtr_lower, 0.4);
  EXPECT_EQ(q.value->viscous->coupling, solver::viscous_coupling::none);
  EXPECT_FALSE(contract::parse_case(minimal_case()).value->viscous);  // absent: inviscid
}

TEST(viscous_case, bad_values_name_the_field) {
  struct bad {
    const char* viscous;
    const char* pointer;
  };
  for (const bad& b : {bad{R"({"reynolds": 0})", "/viscous/reynolds"}, bad{R"({"reynolds": -5})", "/viscous/reynolds"},
                       bad{R"({"reynolds": 1e6, "ncrit": 0.5})", "/viscous/ncrit"},
                       bad{R"({"reynolds": 1e6, "ncrit": 16})", "/viscous/ncrit"},
                       bad{R"({"reynolds": 1e6, "xtr_upper": 1.2})", "/viscous/xtr_upper"},
                       bad{R"({"reynolds": 1e6, "xtr_lower": -0.1})", "/viscous/xtr_lower"},
                       bad{R"({"reynolds": 1e6, "coupling": "full"})", "/viscous/coupling"},
                       bad{R"({"ncrit": 9})", "/viscous"}, bad{R"({"reynolds": 1e6, "mach": 0.2})", "/viscous"}}) {
    const contract::parsed_case p = contract::parse_case(viscous_case(b.viscous));
    ASSERT_FALSE(p.errors.empty()) << b.viscous;
    EXPECT_EQ(p.errors.front().pointer.rfind(b.pointer, 0), 0u) << b.viscous << ": " << describe(p.errors);
  }
}

TEST(viscous_result, validates_against_the_schema_and_has_the_numbers) {
  const contract::parsed_case p = contract::parse_case(viscous_case(R"({"reynolds": 3e6})"));
  ASSERT_TRUE(p.errors.empty());
  const contract::run_outcome out = contract::run_case(p);
  const json& r = out.result;
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", r).empty())
      << describe(check_against_schema("schema/result.schema.json", r));
  ASSERT_TRUE(r.contains("viscous"));
  const json& v = r.at("viscous");
  EXPECT_EQ(v.at("status"), "ok") << v.at("message");
  const double cd = v.at("cd").get<double>();
  EXPECT_GT(cd, 0.004);  // NACA 0012 at Re 3e6, alpha 2: XFOIL 0.0053
  EXPECT_LT(cd, 0.007);
  EXPECT_NEAR(v.at("cd_friction").get<double>() + v.at("cd_pressure").get<double>(), cd, 1e-12);
  EXPECT_TRUE(v.at("transition").at("upper").is_number());
  const std::size_t m = v.at("upper").at("x").size();
  EXPECT_GT(m, 50u);
  for (const char* key : {"s", "ue", "dstar", "theta", "h", "cf", "n", "state"})
    EXPECT_EQ(v.at("upper").at(key).size(), m) << key;
  // CSV: a header and one row per station of both sides.
  const std::string csv = contract::boundary_layer_csv(r);
  std::istringstream is(csv);
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "surface,x,s,ue,dstar,theta,h,cf,n,state");
  std::size_t rows = 0;
  while (std::getline(is, line)) ++rows;
  EXPECT_EQ(rows, m + v.at("lower").at("x").size());
  EXPECT_TRUE(contract::boundary_layer_csv(json::object()).empty());
}

TEST(viscous_result, a_stalled_case_says_so_and_gives_no_drag) {
  // NACA 0012 at 18 degrees, Re 1e6: the suction side separates far forward.
  json c = viscous_case(R"({"reynolds": 1e6, "coupling": "none"})");
  c["alpha_deg"] = 18;
  const contract::run_outcome out = contract::run_case(contract::parse_case(c));
  const json& v = out.result.at("viscous");
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", out.result).empty());
  EXPECT_EQ(v.at("status"), "separated");
  EXPECT_THAT(v.at("message").get<std::string>(), ::testing::HasSubstr("separates at x/c"));
  EXPECT_TRUE(v.at("cd").is_null());
  ASSERT_TRUE(v.at("separation").at("upper").is_number());
  EXPECT_LT(v.at("separation").at("upper").get<double>(), 0.9);
}

}  // namespace
}  // namespace shearfoil::contract_test
