// result_to_json: the result document against schema/result.schema.json, and
// the guarantee that NaN or infinity never reaches the JSON as a number.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "contract/assets.hpp"
#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/result_json.hpp"
#include "contract/run_case.hpp"
#include "contract/schema_check.hpp"

namespace shearfoil::contract_test {
namespace {

using contract::check_against_schema;
using contract::result_to_json;

// A result shaped like a real one: 4 panels, a 3 x 3 field.
solver::solve_result sample_result() {
  solver::solve_result r;
  r.cl = 0.25;
  r.cd = 1e-4;
  r.cm_le = -0.06;
  r.cm_c4 = 0.002;
  r.zero_lift_angle_deg = -2.1;
  r.iterations = 3;
  r.residual_history = {1e-2, 1e-3, 5e-5};
  r.reference_speed = r.u_upstream = 13.17;
  r.y_upstream = -0.02;
  r.x_upstream = -5;
  r.nodes = {{1, 0}, {0.5, -0.05}, {0, 0}, {0.5, 0.05}, {1, 0}};
  r.x = {0.8, 0.2, 0.2, 0.8};
  r.y = {-0.03, -0.03, 0.03, 0.03};
  r.sigma = {0.1, -0.1, 0.1, -0.1};
  r.gamma = {0.5, 0.6, 0.7, 0.8};
  r.vs = {1, 1.1, 1.2, 1.0};
  r.cp = {0, -0.2, -0.4, 0};
  r.lower_panels = r.upper_panels = 2;
  r.upper = {{0.2, 0.8}, {0.03, 0.03}, {-0.4, 0}};
  r.lower = {{0.2, 0.8}, {-0.03, -0.03}, {-0.2, 0}};
  solver::grid_field f;
  f.n = 3;
  for (int k = 0; k < 9; ++k) {
    f.x.push_back(k % 3);
    f.y.push_back(k / 3);
    f.u.push_back(1);
    f.v.push_back(0);
    f.onset_vorticity.push_back(0.1);
    f.vorticity.push_back(0.1);
    f.stream_function.push_back(k);
    f.inside.push_back(k == 4);
  }
  r.field = f;
  return r;
}

std::string describe(const std::vector<contract::field_error>& errors) {
  std::string out;
  for (const auto& e : errors) out += "[" + e.pointer + ": " + e.message + "] ";
  return out;
}

TEST(ResultJson, ValidatesAgainstTheResultSchema) {
  auto parsed = contract::parse_case(valid_cases()[2]);
  ASSERT_TRUE(parsed.value);
  json j = result_to_json(sample_result(), parsed.normalized);
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", j).empty())
      << describe(check_against_schema("schema/result.schema.json", j));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["cl"], 0.25);
  EXPECT_EQ(j["reference"]["kind"], "stagnation_streamline");
  EXPECT_EQ(j["reference"]["u_upstream"], 13.17);
  EXPECT_EQ(j["reference"]["x_upstream"], -5);
  EXPECT_EQ(j["panels"]["nodes_x"].size(), 5u);
  EXPECT_EQ(j["panels"]["lower_count"], 2);
  EXPECT_EQ(j["field"]["n"], 3);
  EXPECT_EQ(j["field"]["inside"][4], true);
  EXPECT_EQ(j["field"]["inside"][0], false);
  EXPECT_EQ(j["case"], parsed.normalized);
  EXPECT_EQ(j["solver"]["name"], "shearfoil");
  EXPECT_EQ(j["solver"]["version"], std::string(contract::version()));
}

TEST(ResultJson, FailureStatusWithEmptyArraysIsValid) {
  solver::solve_result r;
  r.status = solver::solve_status::bad_geometry;
  r.message = "panels cross near x = 0.98";
  r.converged = false;
  r.reference_is_stagnation = false;
  json j = result_to_json(r, contract::parse_case(minimal_case()).normalized);
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", j).empty())
      << describe(check_against_schema("schema/result.schema.json", j));
  EXPECT_EQ(j["status"], "bad_geometry");
  EXPECT_EQ(j["reference"]["kind"], "fixed");
  EXPECT_FALSE(j.contains("field"));
}

TEST(ResultJson, EveryStatusIsInTheSchema) {
  for (auto s : {solver::solve_status::ok, solver::solve_status::not_converged, solver::solve_status::canceled,
                 solver::solve_status::bad_input, solver::solve_status::bad_geometry,
                 solver::solve_status::singular}) {
    solver::solve_result r;
    r.status = s;
    json j = result_to_json(r, json::object());
    EXPECT_TRUE(check_against_schema("schema/result.schema.json", j).empty()) << solver::to_string(s);
  }
}

// A non-finite value is a solver bug; it must show up as a schema failure
// (null where a number belongs), never as "NaN" text in the JSON.
TEST(ResultJson, NonFiniteValuesNeverBecomeNumbers) {
  auto r = sample_result();
  r.cl = std::numeric_limits<double>::quiet_NaN();
  r.cp[1] = std::numeric_limits<double>::infinity();
  json j = result_to_json(r, json::object());
  EXPECT_TRUE(j["cl"].is_null());
  EXPECT_TRUE(j["panels"]["cp"][1].is_null());
  const std::string text = j.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  auto errors = check_against_schema("schema/result.schema.json", j);
  ASSERT_EQ(errors.size(), 2u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, "/cl");
  EXPECT_EQ(errors[1].pointer, "/panels/cp/1");
}

// The result schema's second form: a sweep result (and its errors, narrowed
// to the form the document is closest to).
TEST(ResultJson, SweepResultsAgainstTheResultSchema) {
  json polar = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"},
                               "sweep": {"type": "polar", "alpha_deg": [0, 2]}})");
  auto parsed = contract::parse_case(polar);
  ASSERT_TRUE(parsed.value) << describe(parsed.errors);
  json j = contract::run_case(parsed).result;
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", j).empty())
      << describe(check_against_schema("schema/result.schema.json", j));
  EXPECT_FALSE(j.contains("cl"));
  EXPECT_EQ(j["kind"], "polar");

  json broken = j;
  broken["table"].erase("units");
  auto errors = check_against_schema("schema/result.schema.json", broken);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, "/table/units");
  broken = j;
  broken["kind"] = "tornado";
  errors = check_against_schema("schema/result.schema.json", broken);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, "/kind");
  broken = j;
  broken["failed_rows"] = -1;
  errors = check_against_schema("schema/result.schema.json", broken);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, "/failed_rows");
}

// A single result may carry a station; its computed values may be null, its position may not.
TEST(ResultJson, StationObjectInTheSingleResult) {
  json j = result_to_json(sample_result(), json::object());
  j["station"] = {{"x", -1000}, {"altitude", 250}, {"wind_u", -4.5}, {"wind_w", -1.7}, {"local_speed", 1.04},
                  {"flow_angle_deg", -0.95}, {"cl_prime", 0.62}, {"cm_le_prime", -0.33}, {"cm_c4_prime", -0.17}};
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", j).empty())
      << describe(check_against_schema("schema/result.schema.json", j));
  j["station"]["cl_prime"] = nullptr;
  EXPECT_TRUE(check_against_schema("schema/result.schema.json", j).empty());
  j["station"]["x"] = nullptr;
  auto errors = check_against_schema("schema/result.schema.json", j);
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, "/station/x");
  j["station"].erase("x");
  j["station"]["y"] = 3;
  errors = check_against_schema("schema/result.schema.json", j);
  EXPECT_EQ(errors.size(), 2u) << describe(errors);
}

TEST(Schemas, EmbeddedAndDraft07) {
  for (const char* path : {"schema/case.schema.json", "schema/result.schema.json"}) {
    auto text = contract::find_asset(path);
    ASSERT_TRUE(text) << path;
    json s = json::parse(*text);
    EXPECT_EQ(s["$schema"], "http://json-schema.org/draft-07/schema#");
    // valijson ignores later drafts' keywords: none may appear.
    const std::string t(*text);
    for (const char* later : {"\"dependentRequired\"", "\"dependentSchemas\"", "\"unevaluatedProperties\"",
                              "\"$defs\"", "\"prefixItems\""})
      EXPECT_EQ(t.find(later), std::string::npos) << path << " uses " << later;
  }
}

// Every property of the case schema says what it is, with units.
TEST(Schemas, EveryCasePropertyIsDescribed) {
  json s = json::parse(*contract::find_asset("schema/case.schema.json"));
  std::vector<std::string> missing;
  auto visit = [&](auto&& self, const json& node, const std::string& where) -> void {
    if (!node.is_object()) return;
    if (auto props = node.find("properties"); props != node.end()) {
      for (auto it = props->begin(); it != props->end(); ++it) {
        const json& p = *it;
        bool described = p.contains("description") || it.key() == "type";
        if (!described && p.contains("$ref"))
          described = s.at(json::json_pointer(p["$ref"].get<std::string>().substr(1))).contains("description");
        if (!described) missing.push_back(where + "/" + it.key());
        self(self, p, where + "/" + it.key());
      }
    }
    for (const char* k : {"definitions", "items"}) {
      if (auto d = node.find(k); d != node.end() && d->is_object()) {
        if (std::string(k) == "definitions")
          for (auto it = d->begin(); it != d->end(); ++it) self(self, *it, where + "/" + it.key());
        else
          self(self, *d, where + "/items");
      }
    }
    if (auto o = node.find("oneOf"); o != node.end())
      for (const auto& b : *o) self(self, b, where);
  };
  visit(visit, s, "");
  EXPECT_TRUE(missing.empty()) << ::testing::PrintToString(missing);
}

}  // namespace
}  // namespace shearfoil::contract_test
