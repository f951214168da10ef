// parse_case: schema validation with one error per failing field, the checks
// the schema cannot express, conversion to solver::solve_case, and the
// normalized case with every default filled in.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <string>
#include <thread>
#include <variant>

#include "contract/assets.hpp"
#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/schema_check.hpp"

namespace shearfoil::contract_test {
namespace {

using contract::field_error;
using contract::parse_case;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// The errors for `doc` with `patch` merged in (RFC 7386: null removes).
std::vector<field_error> errors_with(const json& patch, json doc = minimal_case()) {
  doc.merge_patch(patch);
  return parse_case(doc).errors;
}

TEST(ParseCase, AcceptsEveryValidForm) {
  for (const auto& doc : valid_cases()) {
    auto p = parse_case(doc);
    EXPECT_TRUE(p.errors.empty()) << doc.dump() << " -> " << describe(p.errors);
    EXPECT_TRUE(p.value.has_value());
  }
}

// The schema's defaults are the solver header's defaults.
TEST(ParseCase, DefaultsMatchTheSolverTypes) {
  auto p = parse_case(minimal_case());
  ASSERT_TRUE(p.value) << describe(p.errors);
  const solver::solve_case& c = *p.value;
  const solver::solve_case d{};
  EXPECT_EQ(c.panels.upper, d.panels.upper);
  EXPECT_EQ(c.panels.lower, d.panels.lower);
  EXPECT_DOUBLE_EQ(c.panels.control_point, d.panels.control_point);
  EXPECT_DOUBLE_EQ(c.alpha_deg, d.alpha_deg);
  ASSERT_TRUE(std::holds_alternative<solver::uniform_flow>(c.onset));
  EXPECT_DOUBLE_EQ(std::get<solver::uniform_flow>(c.onset).speed, 1.0);
  EXPECT_FALSE(c.vertical_draft.has_value());
  EXPECT_DOUBLE_EQ(c.grid_domain.size, d.grid_domain.size);
  EXPECT_EQ(c.grid_domain.grid, d.grid_domain.grid);
  EXPECT_DOUBLE_EQ(c.grid_domain.center.x, d.grid_domain.center.x);
  EXPECT_DOUBLE_EQ(c.grid_domain.center.y, d.grid_domain.center.y);
  EXPECT_EQ(c.iterate.max, d.iterate.max);
  EXPECT_DOUBLE_EQ(c.iterate.tolerance, d.iterate.tolerance);
  EXPECT_DOUBLE_EQ(c.iterate.relaxation, d.iterate.relaxation);
  EXPECT_EQ(c.cp_reference.stagnation_streamline, d.cp_reference.stagnation_streamline);
  EXPECT_EQ(c.want_field, d.want_field);

  const json& n = p.normalized;
  EXPECT_EQ(n["panels"], 100);
  EXPECT_EQ(n["upper_panels"], 50);
  EXPECT_EQ(n["lower_panels"], 50);
  EXPECT_EQ(n["control_point"], 0.6);
  EXPECT_EQ(n["alpha_deg"], 0);
  EXPECT_EQ(n["onset"], json::parse(R"({"type": "uniform", "speed": 1})"));
  EXPECT_EQ(n["airfoil"], json::parse(R"({"type": "naca4", "code": "0012", "trailing_edge": "standard_closed"})"));
  EXPECT_EQ(n["domain"], json::parse(R"({"size": 10, "grid": 41, "center": [0, 0]})"));
  EXPECT_EQ(n["iteration"], json::parse(R"({"max": 100, "tolerance": 0.0001, "relaxation": 0.7})"));
  EXPECT_EQ(n["reference"], "stagnation_streamline");
  EXPECT_EQ(n["datum"], "stagnation_height");
  EXPECT_EQ(c.datum.kind, d.datum.kind);
  EXPECT_EQ(n["output"], json::parse(R"({"field": false})"));
  EXPECT_FALSE(n.contains("draft"));
  EXPECT_FALSE(n.contains("name"));
  EXPECT_FALSE(n.contains("priority"));
}

TEST(ParseCase, JoukowskiDefaultsMatchTheSolverTypes) {
  auto p = parse_case(json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "uniform"}})"));
  ASSERT_TRUE(p.value) << describe(p.errors);
  const auto& j = std::get<solver::joukowski>(p.value->shape);
  const solver::joukowski d{};
  EXPECT_DOUBLE_EQ(j.center.x, d.center.x);
  EXPECT_DOUBLE_EQ(j.center.y, d.center.y);
  EXPECT_DOUBLE_EQ(j.radius, d.radius);
  EXPECT_EQ(p.normalized["airfoil"], json::parse(R"({"type": "joukowski", "center": [-0.05, 0.05], "radius": 0.5})"));
}

// The normalized case is itself a valid case that normalizes to itself, and
// converts to the same solver case.
TEST(ParseCase, NormalizedCaseIsAFixedPoint) {
  for (const auto& doc : valid_cases()) {
    auto p = parse_case(doc);
    ASSERT_TRUE(p.value) << describe(p.errors);
    EXPECT_TRUE(contract::check_against_schema("schema/case.schema.json", p.normalized).empty());
    auto again = parse_case(p.normalized);
    ASSERT_TRUE(again.value) << p.normalized.dump() << " -> " << describe(again.errors);
    EXPECT_EQ(again.normalized, p.normalized);
    EXPECT_EQ(again.value->panels.upper, p.value->panels.upper);
    EXPECT_EQ(again.value->panels.lower, p.value->panels.lower);
  }
}

TEST(ParseCase, NacaCodeDigits) {
  auto p = parse_case(json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"}, "onset": {"type": "uniform"}})"));
  ASSERT_TRUE(p.value);
  const auto& n = std::get<solver::naca4>(p.value->shape);
  EXPECT_DOUBLE_EQ(n.camber, 0.02);
  EXPECT_DOUBLE_EQ(n.camber_position, 0.4);
  EXPECT_DOUBLE_EQ(n.thickness, 0.12);
  EXPECT_EQ(n.trailing_edge, solver::naca_trailing_edge::standard_closed);

  p = parse_case(json::parse(
      R"({"airfoil": {"type": "naca4", "code": "0015", "trailing_edge": "closed_form"}, "onset": {"type": "uniform"}})"));
  ASSERT_TRUE(p.value);
  const auto& s = std::get<solver::naca4>(p.value->shape);
  EXPECT_DOUBLE_EQ(s.camber, 0.0);
  EXPECT_DOUBLE_EQ(s.thickness, 0.15);
  EXPECT_EQ(s.trailing_edge, solver::naca_trailing_edge::closed_form);
}

TEST(ParseCase, NacaParameters) {
  auto p = parse_case(json::parse(R"({"airfoil": {"type": "naca4", "camber": 0.04, "camber_position": 0.3,
                                      "thickness": 0.1}, "onset": {"type": "uniform"}})"));
  ASSERT_TRUE(p.value) << describe(p.errors);
  const auto& n = std::get<solver::naca4>(p.value->shape);
  EXPECT_DOUBLE_EQ(n.camber, 0.04);
  EXPECT_DOUBLE_EQ(n.camber_position, 0.3);
  EXPECT_DOUBLE_EQ(n.thickness, 0.1);
}

TEST(ParseCase, NacaSemanticChecks) {
  expect_one_error(errors_with({{"airfoil", {{"code", "2012"}}}}), "/airfoil/code", "camber position");
  expect_one_error(errors_with({{"airfoil", {{"code", "2400"}}}}), "/airfoil/code", "thickness");
  expect_one_error(errors_with({{"airfoil", {{"type", "naca4"}, {"code", nullptr}, {"camber", 0.02},
                                             {"camber_position", 0}, {"thickness", 0.12}}}}),
                   "/airfoil/camber_position", "> 0 when camber > 0");
  EXPECT_TRUE(errors_with({{"airfoil", {{"code", "0412"}}}}).empty());  // symmetric: position ignored
}

TEST(ParseCase, OnsetsAndDrafts) {
  auto p = parse_case(valid_cases()[2]);
  ASSERT_TRUE(p.value);
  const auto& g = std::get<solver::gaussian_jet>(p.value->onset);
  EXPECT_DOUBLE_EQ(g.speed, 13);
  EXPECT_DOUBLE_EQ(g.amplitude, 0.5);
  EXPECT_DOUBLE_EQ(g.width, 1.5);
  EXPECT_EQ(p.value->panels.upper, 29);
  EXPECT_EQ(p.value->panels.lower, 19);
  EXPECT_EQ(p.normalized["panels"], 48);
  EXPECT_TRUE(p.value->want_field);
  EXPECT_EQ(p.value->grid_domain.grid, 21);
  EXPECT_DOUBLE_EQ(p.value->grid_domain.center.x, 0.5);

  p = parse_case(valid_cases()[1]);
  ASSERT_TRUE(p.value);
  const auto& s = std::get<solver::linear_shear>(p.value->onset);
  EXPECT_DOUBLE_EQ(s.speed, 10);
  EXPECT_DOUBLE_EQ(s.shear, 0.5);
  EXPECT_FALSE(p.value->cp_reference.stagnation_streamline);
  EXPECT_DOUBLE_EQ(p.value->cp_reference.speed, 10);
  EXPECT_EQ(p.normalized["priority"], 5);
  EXPECT_EQ(p.normalized["name"], "2412 in shear");

  p = parse_case(valid_cases()[3]);
  ASSERT_TRUE(p.value && p.value->vertical_draft);
  EXPECT_EQ(p.value->vertical_draft->shape, solver::draft_shape::uniform);
  EXPECT_FALSE(p.value->vertical_draft->downward);
  EXPECT_DOUBLE_EQ(p.value->vertical_draft->speed, 0.5);

  p = parse_case(valid_cases()[4]);
  ASSERT_TRUE(p.value && p.value->vertical_draft);
  EXPECT_EQ(p.value->vertical_draft->shape, solver::draft_shape::linear);
  EXPECT_TRUE(p.value->vertical_draft->downward);
  EXPECT_DOUBLE_EQ(p.value->vertical_draft->shear, 0.1);
  EXPECT_EQ(p.normalized["draft"]["direction"], "down");

  for (const char* shape : {"cosine", "sine"}) {
    json doc = minimal_case();
    doc["draft"] = {{"type", shape}, {"speed", 1}};
    auto q = parse_case(doc);
    ASSERT_TRUE(q.value && q.value->vertical_draft) << describe(q.errors);
    EXPECT_EQ(q.value->vertical_draft->shape,
              std::string(shape) == "cosine" ? solver::draft_shape::cosine : solver::draft_shape::sine);
  }
}

TEST(ParseCase, Coordinates) {
  auto p = parse_case(valid_cases()[5]);
  ASSERT_TRUE(p.value) << describe(p.errors);
  const auto& c = std::get<solver::coordinates>(p.value->shape);
  ASSERT_EQ(c.points.size(), 11u);
  EXPECT_DOUBLE_EQ(c.points[0].x, 1.0);
  EXPECT_DOUBLE_EQ(c.points[5].x, 0.0);

  // The same section from Selig and Lednicer text.
  for (std::size_t k : {6u, 7u}) {
    auto d = parse_case(valid_cases()[k]);
    ASSERT_TRUE(d.value) << describe(d.errors);
    const auto& e = std::get<solver::coordinates>(d.value->shape);
    ASSERT_EQ(e.points.size(), c.points.size());
    for (std::size_t i = 0; i < e.points.size(); ++i) {
      EXPECT_DOUBLE_EQ(e.points[i].x, c.points[i].x) << k << " " << i;
      EXPECT_DOUBLE_EQ(e.points[i].y, c.points[i].y) << k << " " << i;
    }
  }

  json doc = minimal_case();
  doc["airfoil"] = {{"type", "coordinates"}, {"points", {{1, 0}, {1, 0}, {0, 0}, {1, 0}}}};
  expect_one_error(parse_case(doc).errors, "/airfoil/points", "at least 3 distinct points");
  doc["airfoil"] = {{"type", "coordinates"}, {"points", {{1, 0}, {0, 0}}}};
  expect_one_error(parse_case(doc).errors, "/airfoil/points", "must be an array of 3 to 5000 points");
  doc["airfoil"] = {{"type", "coordinates"}, {"points", {{1, 0}, {0, 0}, {0.5, "x"}}}};
  expect_one_error(parse_case(doc).errors, "/airfoil/points/2/1", "must be a number");
  doc["airfoil"] = {{"type", "coordinates"}, {"points", {{1, 0}, {0, 0}, {0.5, 1e300}}}};
  expect_one_error(parse_case(doc).errors, "/airfoil/points/2/1", "between -1000000 and 1000000");
  doc["airfoil"] = {{"type", "coordinates"}, {"dat", "name\n1 0\n0.5 0.1\n0 0\n0.5 -0.1 0.3\n1 0\n"}};
  expect_one_error(parse_case(doc).errors, "/airfoil/dat", "line 5: expected two numbers");
  doc["airfoil"] = {{"type", "coordinates"}, {"dat", "1 0\n1 0\n1 0\n"}};
  expect_one_error(parse_case(doc).errors, "/airfoil/dat", "at least 3 distinct points");
  doc["airfoil"] = {{"type", "coordinates"}, {"dat", "1 0\n0 1e300\n0 -1\n"}};
  expect_one_error(parse_case(doc).errors, "/airfoil/dat", "between -1000000 and 1000000");
  doc["airfoil"] = {{"type", "coordinates"}, {"dat", std::string(400001, ' ')}};
  expect_one_error(parse_case(doc).errors, "/airfoil/dat", "at most 400000 characters");
}

TEST(ParseCase, JoukowskiMustEncloseTheOrigin) {
  json doc = minimal_case();
  doc["airfoil"] = {{"type", "joukowski"}, {"center", {-0.3, 0.4}}, {"radius", 0.5}};
  expect_one_error(parse_case(doc).errors, "/airfoil/radius", "enclose the origin");
  doc["airfoil"] = {{"type", "joukowski"}, {"center", {-0.3, 0.39}}, {"radius", 0.5}};
  EXPECT_TRUE(parse_case(doc).errors.empty());
  doc["airfoil"] = {{"type", "joukowski"}, {"center", {0.7, 0.0}}};  // default radius 0.5
  expect_one_error(parse_case(doc).errors, "/airfoil/center", "enclose the origin");
  doc["airfoil"] = {{"type", "joukowski"}, {"radius", -1}};
  expect_one_error(parse_case(doc).errors, "/airfoil/radius", "> 0");
}

// ---------------------------------------------------------------- bad input, by class

TEST(ParseCase, Datum) {
  const json jet = {{"onset", {{"type", "gaussian"}, {"amplitude", 1}, {"width", 1}}}};
  auto parsed = [&](const json& datum) {
    json doc = minimal_case();
    doc.merge_patch(jet);
    doc["datum"] = datum;
    auto p = parse_case(doc);
    EXPECT_TRUE(p.errors.empty()) << describe(p.errors);
    return p.value.value_or(solver::solve_case{});
  };
  EXPECT_EQ(parsed("stagnation_height").datum.kind, solver::datum_kind::stagnation_height);
  EXPECT_EQ(parsed("inflow_edge").datum.kind, solver::datum_kind::inflow_edge);
  const solver::solve_case h = parsed({{"height", -0.25}});
  EXPECT_EQ(h.datum.kind, solver::datum_kind::height);
  EXPECT_DOUBLE_EQ(h.datum.height, -0.25);
}

TEST(ParseCaseBadInput, Datum) {
  expect_one_error(errors_with({{"datum", {{"height", 101}}}}), "/datum/height", "100");
  expect_one_error(errors_with({{"datum", {{"height", 0.1}, {"at", 2}}}}), "/datum/at", "");
  EXPECT_EQ(errors_with({{"datum", "upstream"}}).at(0).pointer, "/datum");
  expect_one_error(errors_with({{"datum", {{"height", 0.1}}}, {"draft", {{"type", "cosine"}, {"speed", 1}}}}),
                   "/datum", "without a draft");
}

// NACA 5-digit by code: the digits become the solver's section, and codes
// that name no tabulated mean line are refused at /airfoil/code.
TEST(ParseCase, Naca5CodesAndTheirErrors) {
  json doc = minimal_case();
  doc["airfoil"] = {{"type", "naca5"}, {"code", "23012"}};
  auto p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  const auto& n = std::get<solver::naca5>(p.value->shape);
  EXPECT_EQ(n.design_lift, 2);
  EXPECT_EQ(n.camber_position, 3);
  EXPECT_FALSE(n.reflexed);
  EXPECT_DOUBLE_EQ(n.thickness, 0.12);
  EXPECT_EQ(p.normalized["airfoil"]["trailing_edge"], "standard_closed");
  doc["airfoil"]["code"] = "23112";
  p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_TRUE(std::get<solver::naca5>(p.value->shape).reflexed);
  doc["airfoil"]["code"] = "21112";
  expect_one_error(parse_case(doc).errors, "/airfoil/code", "2 to 5 for the reflexed mean line");
  doc["airfoil"]["code"] = "26012";
  expect_one_error(parse_case(doc).errors, "/airfoil/code", "1 to 5 for the standard mean line");
  doc["airfoil"]["code"] = "03012";
  expect_one_error(parse_case(doc).errors, "/airfoil/code", "must be 1 to 9");
  doc["airfoil"]["code"] = "23212";
  expect_one_error(parse_case(doc).errors, "/airfoil/code", "0 (standard mean line) or 1 (reflexed)");
  doc["airfoil"]["code"] = "23000";
  expect_one_error(parse_case(doc).errors, "/airfoil/code", "must not be 00");
  doc["airfoil"]["code"] = "2301";
  expect_one_error(parse_case(doc).errors, "/airfoil/code", "");
}

TEST(ParseCaseBadInput, UnknownType) {
  expect_one_error(errors_with({{"airfoil", {{"type", "naca6"}}}}), "/airfoil/type",
                   "must be one of naca4, naca5, joukowski, coordinates");
  expect_one_error(errors_with({{"onset", {{"type", "shear"}}}}), "/onset/type",
                   "must be one of uniform, linear_shear, gaussian");
  expect_one_error(errors_with({{"draft", {{"type", "tornado"}, {"speed", 1}}}}), "/draft/type",
                   "must be one of uniform, linear, gaussian, cosine, sine");
  expect_one_error(errors_with({{"onset", {{"type", 3}}}}), "/onset/type", "must be one of");
  expect_one_error(errors_with({{"onset", {{"type", nullptr}}}}), "/onset/type", "is required");
}

TEST(ParseCaseBadInput, OddPanels) {
  for (int n : {3, 5, 99, 101, 1999})
    expect_one_error(errors_with({{"panels", n}}), "/panels", "must be an even integer between 4 and 2000");
}

TEST(ParseCaseBadInput, AbsurdPanelCount) {
  for (json n : {json(0), json(2), json(-100), json(2002), json(100000), json(1e12), json(18446744073709551615ull)})
    expect_one_error(errors_with({{"panels", n}}), "/panels", "must be an even integer between 4 and 2000");
  expect_one_error(errors_with({{"upper_panels", 1001}, {"lower_panels", 20}}), "/upper_panels",
                   "between 2 and 1000");
}

TEST(ParseCaseBadInput, PanelSplit) {
  expect_one_error(errors_with({{"upper_panels", 29}}), "/lower_panels", "is required when 'upper_panels' is given");
  expect_one_error(errors_with({{"lower_panels", 19}}), "/upper_panels", "is required when 'lower_panels' is given");
  expect_one_error(errors_with({{"upper_panels", 29}, {"lower_panels", 19}, {"panels", 50}}), "/panels",
                   "must equal upper_panels + lower_panels = 48");
  EXPECT_TRUE(errors_with({{"upper_panels", 29}, {"lower_panels", 19}, {"panels", 48}}).empty());
  auto odd = parse_case(json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"},
      "onset": {"type": "uniform"}, "upper_panels": 29, "lower_panels": 20})"));
  ASSERT_TRUE(odd.value) << describe(odd.errors);
  EXPECT_EQ(odd.value->panels.upper + odd.value->panels.lower, 49);
  EXPECT_FALSE(odd.normalized.contains("panels"));  // an odd total cannot be "panels"
}

TEST(ParseCaseBadInput, ControlPointAtOrBelowHalf) {
  for (double rcp : {0.5, 0.3, 0.0, -1.0, 1.0, 1.0001, 2.0})
    expect_one_error(errors_with({{"control_point", rcp}}), "/control_point", "must be > 0.5 and < 1");
  EXPECT_TRUE(errors_with({{"control_point", 0.5000001}}).empty());
  EXPECT_TRUE(errors_with({{"control_point", 0.9999999}}).empty());
}

TEST(ParseCaseBadInput, NegativeSpeed) {
  expect_one_error(errors_with({{"onset", {{"speed", -1}}}}), "/onset/speed", "must be > 0");
  expect_one_error(errors_with({{"onset", {{"speed", 0}}}}), "/onset/speed", "must be > 0");
  // The discriminator picks the branch, so a Gaussian jet's bad speed is named as such.
  expect_one_error(errors_with({{"onset", {{"type", "gaussian"}, {"speed", -2}, {"amplitude", 1}, {"width", 1}}}}),
                   "/onset/speed", "must be > 0 and ≤ 10000");
  expect_one_error(errors_with({{"draft", {{"type", "uniform"}, {"speed", -0.1}}}}), "/draft/speed", "must be between 0 and 10000");
  expect_one_error(errors_with({{"reference", {{"speed", -5}}}}), "/reference/speed", "must be > 0");
  expect_one_error(errors_with({{"onset", {{"type", "gaussian"}, {"amplitude", -1}, {"width", 1}}}}),
                   "/onset/amplitude", "between -0.95 and 100");
  expect_one_error(errors_with({{"onset", {{"type", "gaussian"}, {"amplitude", 1}, {"width", 0}}}}),
                   "/onset/width", "must be > 0");
  expect_one_error(errors_with({{"onset", {{"type", "linear_shear"}, {"shear", 1e5}}}}), "/onset/shear",
                   "between -10000 and 10000");
}

TEST(ParseCaseBadInput, GridTooLarge) {
  expect_one_error(errors_with({{"domain", {{"grid", 322}}}}), "/domain/grid", "must be an integer between 5 and 321");
  expect_one_error(errors_with({{"domain", {{"grid", 100000}}}}), "/domain/grid", "between 5 and 321");
  expect_one_error(errors_with({{"domain", {{"grid", 4}}}}), "/domain/grid", "between 5 and 321");
  expect_one_error(errors_with({{"domain", {{"size", 1000}}}}), "/domain/size", "between 2 and 100");
  expect_one_error(errors_with({{"iteration", {{"max", 1000000}}}}), "/iteration/max", "between 1 and 1000");
  expect_one_error(errors_with({{"iteration", {{"tolerance", 0}}}}), "/iteration/tolerance", "> 0 and ≤ 1");
  expect_one_error(errors_with({{"iteration", {{"relaxation", 0}}}}), "/iteration/relaxation", "> 0 and ≤ 1");
  expect_one_error(errors_with({{"iteration", {{"relaxation", 1.5}}}}), "/iteration/relaxation", "> 0 and ≤ 1");
}

// The grid square must hold the airfoil with a quarter-chord margin (as
// solver::validate requires).
TEST(ParseCaseBadInput, DomainMustContainTheAirfoil) {
  expect_one_error(errors_with({{"domain", {{"size", 2}}}}), "/domain/size", "quarter-chord margin");
  EXPECT_TRUE(errors_with({{"domain", {{"size", 2}, {"center", {0.5, 0}}}}}).empty());
  EXPECT_TRUE(errors_with({{"domain", {{"size", 2.5}}}}).empty());
  expect_one_error(errors_with({{"domain", {{"center", {5, 0}}}}}), "/domain/center", "spans x from 0 to 10");
  expect_one_error(errors_with({{"domain", {{"center", {0.5, 4.8}}}}}), "/domain/center", "quarter-chord margin");
}

TEST(ParseCaseBadInput, MissingAirfoilOrOnset) {
  expect_one_error(errors_with({{"airfoil", nullptr}}), "/airfoil", "is required");
  expect_one_error(errors_with({{"onset", nullptr}}), "/onset", "is required");
  auto both = parse_case(json::object()).errors;
  EXPECT_EQ(both.size(), 2u) << describe(both);
  expect_one_error(errors_with({{"airfoil", {{"code", nullptr}}}}), "/airfoil",
                   "needs 'code' or 'camber', 'camber_position' and 'thickness'");
  expect_one_error(errors_with({{"airfoil", {{"type", "coordinates"}, {"code", nullptr}}}}), "/airfoil",
                   "needs 'points' or 'dat'");
  expect_one_error(errors_with({{"onset", {{"type", "linear_shear"}}}}), "/onset/shear", "is required");
}

TEST(ParseCaseBadInput, UnknownProperty) {
  auto e = errors_with({{"panles", 100}});
  expect_one_error(e, "/panles", "unknown property 'panles'");
  EXPECT_THAT(e[0].message, HasSubstr("did you mean 'panels'?"));
  expect_one_error(errors_with({{"domain", {{"sise", 10}}}}), "/domain/sise", "unknown property 'sise'");
  expect_one_error(errors_with({{"onset", {{"sped", 3}}}}), "/onset/sped", "unknown property 'sped'");
  expect_one_error(errors_with({{"airfoil", {{"thickness", 0.1}}}}), "/airfoil/thickness",
                   "unknown property 'thickness'");
  // Every unknown property is named, not just the first.
  auto two = errors_with({{"foo", 1}, {"bar", 2}});
  EXPECT_EQ(two.size(), 2u) << describe(two);
  // Parameters of the wrong form: the form the user's properties fit is reported.
  auto wrong = errors_with({{"airfoil", {{"code", nullptr}, {"camber", 0.02}}}});
  ASSERT_EQ(wrong.size(), 2u) << describe(wrong);
  EXPECT_EQ(wrong[0].pointer, "/airfoil/camber_position");
  EXPECT_EQ(wrong[1].pointer, "/airfoil/thickness");
}

TEST(ParseCaseBadInput, WrongTypes) {
  expect_one_error(errors_with({{"panels", "100"}}), "/panels", "must be an even integer");
  expect_one_error(errors_with({{"panels", 100.5}}), "/panels", "must be an even integer");
  // JSON Schema counts 100.0 as an integer.
  EXPECT_TRUE(errors_with({{"panels", 100.0}, {"domain", {{"grid", 21.0}}}}).empty());
  expect_one_error(errors_with({{"alpha_deg", "4"}}), "/alpha_deg", "must be a number between -30 and 30");
  expect_one_error(errors_with({{"alpha_deg", 45}}), "/alpha_deg", "must be between -30 and 30");
  expect_one_error(errors_with({{"output", {{"field", 1}}}}), "/output/field", "must be true or false");
  expect_one_error(errors_with({{"output", true}}), "/output", "must be an object");
  expect_one_error(errors_with({{"airfoil", "naca0012"}}), "/airfoil",
                   "must be an object with \"type\" one of naca4, naca5, joukowski, coordinates");
  expect_one_error(errors_with({{"airfoil", {{"code", 2412}}}}), "/airfoil/code", "must be a string matching");
  expect_one_error(errors_with({{"airfoil", {{"code", "24120"}}}}), "/airfoil/code", "such as \"2412\"");
  expect_one_error(errors_with({{"reference", 5}}), "/reference",
                   "must be \"stagnation_streamline\" or an object with 'speed'");
  expect_one_error(errors_with({{"reference", "fixed"}}), "/reference", "must be \"stagnation_streamline\"");
  expect_one_error(errors_with({{"domain", {{"center", {1}}}}}), "/domain/center", "must be an array of 2 numbers");
  expect_one_error(errors_with({{"draft", {{"type", "uniform"}, {"speed", 1}, {"direction", "sideways"}}}}),
                   "/draft/direction", "must be one of down, up");
  expect_one_error(errors_with({{"name", std::string(201, 'x')}}), "/name", "at most 200 characters");
  expect_one_error(errors_with({{"priority", 1000}}), "/priority", "between -100 and 100");
  expect_one_error(errors_with({{"airfoil", {{"trailing_edge", "open"}}}}), "/airfoil/trailing_edge",
                   "must be one of standard_closed, closed_form");
}

TEST(ParseCaseBadInput, NotAnObject) {
  for (const char* text : {"[]", "5", "null", "\"case\"", "true"})
    expect_one_error(parse_case(json::parse(text)).errors, "", "must be an object");
}

TEST(ParseCaseBadInput, SeveralErrorsAreAllReported) {
  auto e = errors_with({{"panels", 3}, {"alpha_deg", 99}, {"domain", {{"grid", 1}}}});
  EXPECT_EQ(e.size(), 3u) << describe(e);
}

TEST(ParseCaseBadInput, PointersAreEscapedAndMessagesOneLine) {
  auto e = errors_with({{"a/b~c", 1}});
  expect_one_error(e, "/a~1b~0c", "unknown property 'a/b~c'");
  e = errors_with({{"bad\nkey", 1}});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].message.find('\n'), std::string::npos);
  EXPECT_THAT(e[0].message, HasSubstr("bad\\u000akey"));
  EXPECT_EQ(contract::summarize(e).find('\n'), std::string::npos);
}

TEST(ParseCase, Summarize) {
  EXPECT_EQ(contract::summarize({}), "");
  EXPECT_EQ(contract::summarize({{"/panels", "must be even"}}), "/panels: must be even");
  EXPECT_EQ(contract::summarize({{"", "must be an object"}, {"/x", "y"}, {"/z", "w"}}),
            "(root): must be an object (and 2 more)");
}

TEST(ParseCase, SafeFromSeveralThreads) {
  const auto cases = valid_cases();
  std::vector<json> expected;
  for (const auto& c : cases) expected.push_back(parse_case(c).normalized);
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int k = 0; k < 50; ++k) {
        for (std::size_t i = 0; i < cases.size(); ++i)
          if (parse_case(cases[i]).normalized != expected[i]) ++mismatches;
        if (parse_case(json::parse(R"({"panels": 3})")).errors.size() != 3) ++mismatches;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
}

// The validator compiles the build's copies of the schemas without their
// descriptions (validation/*.schema.json): each is the schema as written with
// exactly its string-valued "description" members removed, and it is the
// smaller by at least the bytes of those descriptions.
TEST(SchemaCheck, ValidatesAgainstTheSchemasLessTheirDescriptions) {
  for (const std::string name : {"case", "result"}) {
    auto written = contract::find_asset("schema/" + name + ".schema.json");
    auto copy = contract::find_asset("validation/" + name + ".schema.json");
    ASSERT_TRUE(written && copy) << name;
    json expected = json::parse(*written);
    std::size_t description_bytes = 0;
    std::function<void(json&)> strip = [&](json& node) {
      if (node.is_object()) {
        auto it = node.find("description");
        if (it != node.end() && it->is_string()) {
          description_bytes += it->get<std::string>().size();
          node.erase(it);
        }
        for (auto& [key, value] : node.items()) strip(value);
      } else if (node.is_array()) {
        for (auto& value : node) strip(value);
      }
    };
    strip(expected);
    EXPECT_GT(description_bytes, 0u) << name;
    EXPECT_EQ(json::parse(*copy), expected) << name;
    EXPECT_LE(copy->size() + description_bytes, written->size()) << name;
  }
}

}  // namespace
}  // namespace shearfoil::contract_test
