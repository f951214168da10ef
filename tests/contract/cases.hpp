// Valid case documents shared by the contract tests: one for every airfoil,
// onset and draft form of schema/case.schema.json; and the error assertions.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "contract/schema_check.hpp"

namespace shearfoil::contract_test {

using json = nlohmann::json;

// The errors on one line, for failure messages.
inline std::string describe(const std::vector<contract::field_error>& errors) {
  std::string out;
  for (const auto& e : errors) out += "[" + e.pointer + ": " + e.message + "] ";
  return out;
}

// Exactly one error, at `pointer`, whose message contains `rule`.
inline void expect_one_error(const std::vector<contract::field_error>& errors, const std::string& pointer,
                             const std::string& rule) {
  ASSERT_EQ(errors.size(), 1u) << describe(errors);
  EXPECT_EQ(errors[0].pointer, pointer) << describe(errors);
  EXPECT_THAT(errors[0].message, ::testing::HasSubstr(rule)) << describe(errors);
}

inline json minimal_case() {
  return json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"}})");
}

// A small Selig-order NACA 0012-like polygon (trailing edge -> upper -> leading
// edge -> lower -> trailing edge).
inline json small_polygon() {
  return json::parse(R"([[1,0],[0.75,0.03],[0.5,0.05],[0.25,0.06],[0.1,0.045],[0,0],
                         [0.1,-0.045],[0.25,-0.06],[0.5,-0.05],[0.75,-0.03],[1,0]])");
}

inline std::string small_selig_dat() {
  return "small test section\n"
         "1.0 0.0\n0.75 0.03\n0.5 0.05\n0.25 0.06\n0.1 0.045\n0.0 0.0\n"
         "0.1 -0.045\n0.25 -0.06\n0.5 -0.05\n0.75 -0.03\n1.0 0.0\n";
}

inline std::string small_lednicer_dat() {
  return "small test section (Lednicer)\n"
         "       6.       6.\n"
         "\n"
         " 0.0 0.0\n 0.1 0.045\n 0.25 0.06\n 0.5 0.05\n 0.75 0.03\n 1.0 0.0\n"
         "\n"
         " 0.0 0.0\n 0.1 -0.045\n 0.25 -0.06\n 0.5 -0.05\n 0.75 -0.03\n 1.0 0.0\n";
}

// Every form the schema allows, each a valid case.
inline std::vector<json> valid_cases() {
  std::vector<json> out;
  out.push_back(minimal_case());
  out.push_back(json::parse(R"({
    "airfoil": {"type": "naca4", "code": "2412", "trailing_edge": "closed_form"},
    "panels": 60, "control_point": 0.75, "alpha_deg": 4,
    "onset": {"type": "linear_shear", "speed": 10, "shear": 0.5},
    "reference": {"speed": 10}, "name": "2412 in shear", "priority": 5})"));
  out.push_back(json::parse(R"({
    "airfoil": {"type": "naca4", "camber": 0.04, "camber_position": 0.4, "thickness": 0.15},
    "upper_panels": 29, "lower_panels": 19, "alpha_deg": -3.5,
    "onset": {"type": "gaussian", "speed": 13, "amplitude": 0.5, "width": 1.5},
    "domain": {"size": 8, "grid": 21, "center": [0.5, 0]},
    "iteration": {"max": 30, "tolerance": 0.001, "relaxation": 1}, "output": {"field": true},
    "datum": {"height": 0.1}})"));
  out.push_back(json::parse(R"({
    "airfoil": {"type": "joukowski", "center": [-0.092376, 0], "radius": 1.092376},
    "alpha_deg": 10, "onset": {"type": "uniform", "speed": 2},
    "draft": {"type": "uniform", "speed": 0.5, "direction": "up"}})"));
  out.push_back(json::parse(R"({
    "airfoil": {"type": "joukowski"}, "onset": {"type": "uniform"},
    "draft": {"type": "linear", "speed": 0.2, "shear": 0.1}})"));
  json points = {{"airfoil", {{"type", "coordinates"}, {"points", small_polygon()}}},
                 {"onset", {{"type", "uniform"}}},
                 {"draft", {{"type", "gaussian"}, {"speed", 0.3}, {"amplitude", 1}, {"width", 2}}},
                 {"domain", {{"grid", 21}}}};
  out.push_back(points);
  json selig = {{"airfoil", {{"type", "coordinates"}, {"dat", small_selig_dat()}}},
                {"onset", {{"type", "uniform"}}},
                {"draft", {{"type", "cosine"}, {"speed", 0.3}, {"direction", "down"}}},
                {"domain", {{"grid", 21}}}};
  out.push_back(selig);
  json lednicer = {{"airfoil", {{"type", "coordinates"}, {"dat", small_lednicer_dat()}}},
                   {"onset", {{"type", "uniform"}}},
                   {"draft", {{"type", "sine"}, {"speed", 0.3}}},
                   {"domain", {{"grid", 21}}}};
  out.push_back(lednicer);
  out.push_back(json::parse(R"({
    "airfoil": {"type": "naca4", "code": "0012"}, "panels": 4, "control_point": 0.99,
    "alpha_deg": 30, "onset": {"type": "uniform", "speed": 10000},
    "domain": {"size": 100, "grid": 5}, "iteration": {"max": 1, "tolerance": 1},
    "reference": "stagnation_streamline", "output": {"field": false}, "priority": -100})"));
  return out;
}

}  // namespace shearfoil::contract_test
