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

// Column index by name (fails the test when absent).
std::size_t column(const json& table, const std::string& name) {
  const json& cols = table.at("columns");
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(viscous_sweep, polar_rows_carry_the_single_results_viscous_numbers) {
  // A viscous polar: each row's viscous columns are the single solve's
  // viscous object at that angle; the stalled angle says so and has no drag.
  json c = viscous_case(R"({"reynolds": 3e6})");
  c.erase("alpha_deg");
  c["sweep"] = json::parse(R"({"type": "polar", "alpha_deg": [0, 2, 18]})");
  const contract::parsed_case p = contract::parse_case(c);
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  const contract::run_outcome out = contract::run_case(p);
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", out.result).empty())
      << describe(check_against_schema("schema/result.schema.json", out.result));
  const json& t = out.result.at("table");
  ASSERT_EQ(t.at("rows").size(), 3u);
  EXPECT_EQ(t.at("units").at("transition_upper"), "x/c");
  EXPECT_EQ(t.at("units").at("cd_viscous"), "1");
  for (std::size_t k = 0; k < 2; ++k) {
    json single = viscous_case(R"({"reynolds": 3e6})");
    single["alpha_deg"] = k == 0 ? 0 : 2;
    const json v = contract::run_case(contract::parse_case(single)).result.at("viscous");
    const json& row = t.at("rows")[k];
    EXPECT_NEAR(row[column(t, "cd_viscous")].get<double>(), v.at("cd").get<double>(), 1e-9);
    EXPECT_NEAR(row[column(t, "cd_friction")].get<double>(), v.at("cd_friction").get<double>(), 1e-9);
    EXPECT_NEAR(row[column(t, "cd_pressure")].get<double>(), v.at("cd_pressure").get<double>(), 1e-9);
    EXPECT_NEAR(row[column(t, "transition_upper")].get<double>(), v.at("transition").at("upper").get<double>(), 1e-9);
    EXPECT_NEAR(row[column(t, "transition_lower")].get<double>(), v.at("transition").at("lower").get<double>(), 1e-9);
    EXPECT_EQ(row[column(t, "separated")], false);
    EXPECT_EQ(row[column(t, "viscous_status")], "ok");
    EXPECT_EQ(row[column(t, "coupling")], v.at("coupling"));
  }
  const json& stalled = t.at("rows")[2];
  EXPECT_EQ(stalled[column(t, "separated")], true);
  EXPECT_EQ(stalled[column(t, "viscous_status")], "separated");
  EXPECT_TRUE(stalled[column(t, "cd_viscous")].is_null());
  ASSERT_TRUE(stalled[column(t, "separation_upper")].is_number());
  EXPECT_LT(stalled[column(t, "separation_upper")].get<double>(), 0.9);
  // The CSV has the same columns.
  const std::string csv = contract::table_to_csv(t);
  EXPECT_THAT(csv.substr(0, csv.find_first_of("\r\n")),
              ::testing::HasSubstr("cd_viscous,cd_friction,cd_pressure,transition_upper,transition_lower,"
                                   "separation_upper,separation_lower,separated,viscous_status,coupling"));
  // An inviscid polar has none of them.
  json inviscid = minimal_case();
  inviscid["sweep"] = json::parse(R"({"type": "polar", "alpha_deg": [0, 2]})");
  const json ti = contract::run_case(contract::parse_case(inviscid)).result.at("table");
  for (const json& name : ti.at("columns")) EXPECT_NE(name, "cd_viscous");
}

TEST(viscous_sweep, flight_rows_flag_separation) {
  // A microburst crossing with a viscous NACA 0012: every row has the
  // viscous columns; at 30 degrees of attitude (about 20 degrees to the local
  // wind in the downdraft) the suction side separates (flagged), at 2 degrees
  // it does not.
  for (double attitude : {2.0, 30.0}) {
    json doc = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "panels": 120,
      "domain": {"grid": 21}, "viscous": {"reynolds": 2e6, "coupling": "none"},
      "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "kt"}},
      "sweep": {"type": "flight", "x": [-1500, 0, 1500], "altitudes": [750]}})");
    doc["alpha_deg"] = attitude;
    const contract::parsed_case p = contract::parse_case(doc);
    ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
    const contract::run_outcome out = contract::run_case(p);
    EXPECT_TRUE(check_against_schema("schema/result.schema.json", out.result).empty())
        << describe(check_against_schema("schema/result.schema.json", out.result));
    const json& t = out.result.at("table");
    ASSERT_EQ(t.at("rows").size(), 3u);
    for (const json& row : t.at("rows")) {
      ASSERT_EQ(row[column(t, "status")], "ok") << row;
      const bool separated = row[column(t, "separated")].get<bool>();
      EXPECT_EQ(separated, attitude > 10.0) << row;
      const json& su = row[column(t, "separation_upper")];
      const json& sl = row[column(t, "separation_lower")];
      EXPECT_EQ(separated, (su.is_number() && su.get<double>() < 0.9) || (sl.is_number() && sl.get<double>() < 0.9))
          << row;
      EXPECT_EQ(row[column(t, "cd_viscous")].is_null(), separated) << row;
      if (!separated) {
        const double cd = row[column(t, "cd_viscous")].get<double>();
        EXPECT_GT(cd, 0.004) << row;  // NACA 0012, Re 2e6, a few degrees: 0.005-0.008
        EXPECT_LT(cd, 0.012) << row;
        EXPECT_NEAR(row[column(t, "cd_friction")].get<double>() + row[column(t, "cd_pressure")].get<double>(), cd,
                    1e-12);
      } else {
        EXPECT_LT(row[column(t, "separation_upper")].get<double>(), 0.9) << row;
      }
    }
  }
}

}  // namespace
}  // namespace shearfoil::contract_test
