// run_case: every case kind through the real solver, and the result
// documents it writes (checked against schema/result.schema.json).
//  - a polar's rows are the single solves of its angles;
//  - a flight's table has the spec's columns, altitude-major rows, and the
//    uniform-centre comparison columns;
//  - a constant gridded wind gives the uniform-flow answer at the relative
//    speed and angle;
//  - failed rows are null, never NaN; cancel stops between rows;
//  - table_to_csv writes RFC 4180.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <vector>

#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/result_json.hpp"
#include "contract/run_case.hpp"
#include "contract/schema_check.hpp"

namespace shearfoil::contract_test {
namespace {

using contract::case_kind;
using contract::check_against_schema;
using contract::parse_case;
using contract::run_case;
using contract::run_outcome;
using solver::solve_status;
using ::testing::HasSubstr;

constexpr double ft = 0.3048;

std::string describe(const std::vector<contract::field_error>& errors) {
  std::string out;
  for (const auto& e : errors) out += "[" + e.pointer + ": " + e.message + "] ";
  return out;
}

contract::parsed_case parsed(const json& doc) {
  auto p = parse_case(doc);
  EXPECT_TRUE(p.errors.empty()) << doc.dump() << " -> " << describe(p.errors);
  return p;
}

void expect_valid_result(const json& doc) {
  auto errors = check_against_schema("schema/result.schema.json", doc);
  EXPECT_TRUE(errors.empty()) << describe(errors);
  const std::string text = doc.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
}

// Column index by name.
std::size_t col(const json& table, const std::string& name) {
  const json& cols = table.at("columns");
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// A microburst crossing, small enough to be quick: 3 stations x 2 altitudes, 21 x 21 grid.
json small_flight(bool compare = true) {
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "alpha_deg": 2,
    "domain": {"grid": 21},
    "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "kt"}},
    "sweep": {"type": "flight", "x": [-1500, 0, 1500], "altitudes": [250, 750]}})");
  doc["sweep"]["compare_uniform"] = compare;
  return doc;
}

// ---------------------------------------------------------------- single

TEST(RunCase, SingleCaseIsTheSolverResult) {
  for (const json& doc : {valid_cases()[0], valid_cases()[2]}) {
    auto p = parsed(doc);
    ASSERT_EQ(p.kind, case_kind::single);
    run_outcome out = run_case(p);
    const json expected = contract::result_to_json(solver::solve(*p.value), p.normalized);
    EXPECT_EQ(out.result, expected);
    EXPECT_EQ(out.status, solve_status::ok);
    ASSERT_TRUE(out.cl);
    EXPECT_EQ(*out.cl, expected["cl"].get<double>());
    EXPECT_EQ(out.rows, 0);
    expect_valid_result(out.result);
  }
}

TEST(RunCase, SingleCaseProgressPerIteration) {
  auto p = parsed(valid_cases()[2]);  // a Gaussian jet: iterates
  std::vector<std::pair<int, int>> calls;
  std::vector<double> residuals;
  contract::run_control control;
  control.progress = [&](int done, int total) { calls.emplace_back(done, total); };
  control.iteration = [&](int, double r) { residuals.push_back(r); };
  run_outcome out = run_case(p, control);
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.front(), std::make_pair(1, 0));
  EXPECT_EQ(calls.size(), residuals.size());
  EXPECT_EQ(static_cast<int>(calls.size()), out.result["iterations"].get<int>());
}

TEST(RunCase, ErrorsGiveBadInput) {
  auto p = parse_case(json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "panels": 3,
                                      "onset": {"type": "uniform"}})"));
  ASSERT_FALSE(p.errors.empty());
  run_outcome out = run_case(p);
  EXPECT_EQ(out.status, solve_status::bad_input);
  EXPECT_THAT(out.message, HasSubstr("/panels"));
}

// ---------------------------------------------------------------- polar

TEST(RunCase, PolarRowsEqualSingleSolves) {
  for (const char* onset : {R"({"type": "uniform", "speed": 3})",
                            R"({"type": "gaussian", "speed": 2, "amplitude": 0.3, "width": 1})"}) {
    json doc = json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"}, "panels": 60,
                               "domain": {"grid": 21},
                               "sweep": {"type": "polar", "alpha_deg": [-4, 0, 3.5, 8]}})");
    doc["onset"] = json::parse(onset);
    auto p = parsed(doc);
    ASSERT_EQ(p.kind, case_kind::polar);
    std::vector<std::pair<int, int>> progress;
    contract::run_control control;
    control.progress = [&](int d, int t) { progress.emplace_back(d, t); };
    run_outcome out = run_case(p, control);
    ASSERT_EQ(out.status, solve_status::ok) << out.message;
    expect_valid_result(out.result);
    EXPECT_EQ(out.result["kind"], "polar");
    EXPECT_EQ(out.rows, 4);
    EXPECT_EQ(out.failed_rows, 0);
    EXPECT_EQ(out.result["rows"], 4);
    EXPECT_EQ(progress, (std::vector<std::pair<int, int>>{{1, 4}, {2, 4}, {3, 4}, {4, 4}}));
    const json& table = out.result["table"];
    EXPECT_EQ(table["columns"], json::parse(R"(["alpha_deg", "cl", "cd", "cm_le", "cm_c4", "converged",
                                                  "iterations", "status", "message"])"));
    EXPECT_EQ(table["units"]["alpha_deg"], "deg");
    EXPECT_EQ(out.result["case"], p.normalized);
    for (std::size_t i = 0; i < 4; ++i) {
      const json& row = table["rows"][i];
      json single = doc;
      single.erase("sweep");
      single["alpha_deg"] = p.sweep.alphas_deg[i];
      auto s = parsed(single);
      const solver::solve_result r = solver::solve(*s.value);
      EXPECT_EQ(row[0].get<double>(), p.sweep.alphas_deg[i]);
      const double expected[4] = {r.cl, r.cd, r.cm_le, r.cm_c4};
      for (std::size_t k = 0; k < 4; ++k)
        EXPECT_NEAR(row[1 + k].get<double>(), expected[k], 1e-12) << onset << " alpha " << row[0] << " column " << k;
      EXPECT_EQ(row[5], r.converged);
      EXPECT_EQ(row[6], r.iterations);
      EXPECT_EQ(row[7], "ok");
      EXPECT_EQ(row[8], "");
    }
    // Lift grows with the angle.
    EXPECT_LT(table["rows"][0][1].get<double>(), table["rows"][3][1].get<double>());
  }
}

TEST(RunCase, PolarOfAWindFieldIsStationSolvesAtEachAttitude) {
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "units": {"length": "ft"}, "station": {"x": -1000, "altitude": 500}},
    "sweep": {"type": "polar", "alpha_deg": [0, 4]}})");
  run_outcome out = run_case(parsed(doc));
  ASSERT_EQ(out.status, solve_status::ok) << out.message;
  expect_valid_result(out.result);
  const json& table = out.result["table"];
  EXPECT_EQ(table["columns"], json::parse(R"(["alpha_deg", "cl", "cd", "cm_le", "cm_c4", "cl_prime",
      "cm_le_prime", "cm_c4_prime", "local_speed", "flow_angle_deg", "converged", "iterations", "status",
      "message"])"));
  for (std::size_t i = 0; i < 2; ++i) {
    json station = doc;
    station.erase("sweep");
    station["alpha_deg"] = i == 0 ? 0 : 4;
    run_outcome s = run_case(parsed(station));
    ASSERT_EQ(s.status, solve_status::ok);
    const json& row = table["rows"][i];
    EXPECT_NEAR(row[col(table, "cl")].get<double>(), s.result["cl"].get<double>(), 1e-12);
    EXPECT_NEAR(row[col(table, "cm_le")].get<double>(), s.result["cm_le"].get<double>(), 1e-12);
    EXPECT_NEAR(row[col(table, "cl_prime")].get<double>(), s.result["station"]["cl_prime"].get<double>(), 1e-12);
    EXPECT_EQ(row[col(table, "iterations")], s.result["iterations"]);
  }
}

// ---------------------------------------------------------------- station

TEST(RunCase, StationResultCarriesTheStationAndTheField) {
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "kt"}, "station": {"x": -1000, "altitude": 250}},
    "output": {"field": true}})");
  auto p = parsed(doc);
  ASSERT_EQ(p.kind, case_kind::station);
  std::vector<std::pair<int, int>> progress;
  contract::run_control control;
  control.progress = [&](int d, int t) { progress.emplace_back(d, t); };
  run_outcome out = run_case(p, control);
  ASSERT_EQ(out.status, solve_status::ok) << out.message;
  expect_valid_result(out.result);
  // Iterations (k, 0) as a single case reports them, then the station done.
  ASSERT_GE(progress.size(), 2u);
  EXPECT_EQ(progress.back(), (std::pair<int, int>{1, 1}));
  for (std::size_t k = 0; k + 1 < progress.size(); ++k) EXPECT_EQ(progress[k], (std::pair<int, int>{int(k) + 1, 0}));
  const json& st = out.result["station"];
  EXPECT_EQ(st["x"], -1000.0);
  EXPECT_EQ(st["altitude"], 250.0);
  // Before the axis the outflow blows toward -x (a headwind flying +x) and down.
  const auto& m = std::get<solver::microburst>(*p.wind->model);
  const solver::earth_wind w = m.at(-1000 * ft, 250 * ft);
  EXPECT_NEAR(st["wind_u"].get<double>(), w.u / (1852.0 / 3600.0), 1e-9);
  EXPECT_NEAR(st["wind_w"].get<double>(), w.w / (1852.0 / 3600.0), 1e-9);
  EXPECT_LT(st["wind_u"].get<double>(), 0.0);
  EXPECT_LT(st["wind_w"].get<double>(), 0.0);
  EXPECT_GT(st["local_speed"].get<double>(), 1.0);
  EXPECT_LT(st["flow_angle_deg"].get<double>(), 0.0);
  // Cl' = q^2 (Cl cos theta + Cd sin theta) relates the two references.
  const double q = st["local_speed"].get<double>(), th = st["flow_angle_deg"].get<double>() * std::numbers::pi / 180;
  const double cl = out.result["cl"].get<double>(), cd = out.result["cd"].get<double>();
  EXPECT_NEAR(st["cl_prime"].get<double>(), q * q * (cl * std::cos(th) + cd * std::sin(th)), 1e-9);
  EXPECT_EQ(out.result["field"]["n"], 21);
  ASSERT_TRUE(out.cl);
  EXPECT_EQ(*out.cl, cl);
}

// A constant wind over the whole grid is a uniform onset: speed q = |V_rel| /
// V_air at the angle alpha + theta. The station's Cl (referenced to q) is the
// uniform-flow Cl at that angle.
TEST(RunCase, ConstantGriddedWindGivesTheUniformFlowAnswer) {
  const double V = 100, U = -10, W = -5;  // m/s: a headwind and a downdraft
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "alpha_deg": 3, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "airspeed": 100, "station": {"x": 50, "altitude": 100}, "extrapolation": "edge",
              "field": {"type": "grid", "x0": 0, "z0": 0, "dx": 100, "dz": 200, "nx": 2, "nz": 2}}})");
  doc["onset"]["field"]["u"] = {U, U, U, U};
  doc["onset"]["field"]["w"] = {W, W, W, W};
  const double q = std::hypot(V - U, W) / V;
  const double theta = std::atan2(W, V - U) * 180 / std::numbers::pi;
  json uniform = json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "uniform"}})");
  uniform["alpha_deg"] = 3 + theta;
  const solver::solve_result exact = solver::solve(*parsed(uniform).value);
  for (const char* model : {"rotational", "uniform_center"}) {
    doc["onset"]["model"] = model;
    run_outcome out = run_case(parsed(doc));
    ASSERT_EQ(out.status, solve_status::ok) << model << ": " << out.message;
    const json& st = out.result["station"];
    EXPECT_NEAR(st["local_speed"].get<double>(), q, 1e-12) << model;
    EXPECT_NEAR(st["flow_angle_deg"].get<double>(), theta, 1e-10) << model;
    EXPECT_NEAR(st["wind_u"].get<double>(), U, 1e-12);
    EXPECT_NEAR(out.result["cl"].get<double>(), exact.cl, 1e-6) << model;
    EXPECT_NEAR(out.result["cm_le"].get<double>(), exact.cm_le, 1e-6) << model;
    EXPECT_NEAR(st["cl_prime"].get<double>(),
                q * q * (exact.cl * std::cos(theta * std::numbers::pi / 180) +
                         exact.cd * std::sin(theta * std::numbers::pi / 180)),
                1e-6)
        << model;
  }
}

// ---------------------------------------------------------------- flight

TEST(RunCase, FlightTableColumnsAndOrder) {
  auto p = parsed(small_flight());
  ASSERT_EQ(p.kind, case_kind::flight);
  std::vector<std::pair<int, int>> progress;
  contract::run_control control;
  control.progress = [&](int d, int t) { progress.emplace_back(d, t); };
  run_outcome out = run_case(p, control);
  ASSERT_EQ(out.status, solve_status::ok) << out.message;
  expect_valid_result(out.result);
  EXPECT_EQ(out.result["kind"], "flight");
  EXPECT_EQ(out.rows, 6);
  EXPECT_EQ(out.failed_rows, 0);
  EXPECT_TRUE(out.converged);
  EXPECT_FALSE(out.cl);
  ASSERT_EQ(progress.size(), 6u);
  EXPECT_EQ(progress.back(), std::make_pair(6, 6));
  const json& table = out.result["table"];
  EXPECT_EQ(table["columns"], json::parse(R"(["altitude", "station", "x", "wind_u", "wind_w", "local_speed",
      "flow_angle_deg", "cl_prime", "cm_le_prime", "cm_c4_prime", "cl", "cd", "cm_le", "cm_c4", "converged",
      "status", "message", "cl_prime_uniform", "cm_le_prime_uniform", "cm_c4_prime_uniform"])"));
  EXPECT_EQ(table["units"]["x"], "ft");
  EXPECT_EQ(table["units"]["altitude"], "ft");
  EXPECT_EQ(table["units"]["wind_w"], "kt");
  EXPECT_EQ(table["units"]["local_speed"], "V_air");
  // Altitude-major: every station of 250 ft first, in path order.
  const double altitudes[6] = {250, 250, 250, 750, 750, 750};
  const double xs[3] = {-1500, 0, 1500};
  for (std::size_t k = 0; k < 6; ++k) {
    const json& row = table["rows"][k];
    EXPECT_EQ(row[0].get<double>(), altitudes[k]);
    EXPECT_EQ(row[1].get<int>(), static_cast<int>(k % 3));
    EXPECT_EQ(row[2].get<double>(), xs[k % 3]);
    EXPECT_EQ(row[col(table, "status")], "ok");
    for (const char* c : {"wind_u", "cl_prime", "cm_le_prime", "cl", "cl_prime_uniform"})
      EXPECT_TRUE(row[col(table, c)].is_number()) << c;
  }
  // On the axis the outflow vanishes and the downdraft is strongest: lift
  // drops there against both edges of the path, at each altitude.
  for (std::size_t a = 0; a < 2; ++a) {
    const json& centre = table["rows"][3 * a + 1];
    EXPECT_NEAR(centre[col(table, "wind_u")].get<double>(), 0.0, 1e-9);
    EXPECT_LT(centre[col(table, "wind_w")].get<double>(), table["rows"][3 * a][col(table, "wind_w")].get<double>());
    EXPECT_LT(centre[col(table, "cl_prime")].get<double>(), table["rows"][3 * a][col(table, "cl_prime")].get<double>());
  }
  // Each row is the station solve at that position.
  json station = small_flight();
  station.erase("sweep");
  station["onset"]["station"] = {{"x", 1500}, {"altitude", 750}};
  run_outcome s = run_case(parsed(station));
  ASSERT_EQ(s.status, solve_status::ok);
  const json& last = table["rows"][5];
  EXPECT_NEAR(last[col(table, "cl_prime")].get<double>(), s.result["station"]["cl_prime"].get<double>(), 1e-12);
  EXPECT_NEAR(last[col(table, "cl")].get<double>(), s.result["cl"].get<double>(), 1e-12);
  EXPECT_NEAR(last[col(table, "wind_u")].get<double>(), s.result["station"]["wind_u"].get<double>(), 1e-12);
}

TEST(RunCase, CompareUniformColumnsAreTheUniformCentreModel) {
  run_outcome with = run_case(parsed(small_flight(true)));
  run_outcome without = run_case(parsed(small_flight(false)));
  json uniform_doc = small_flight(false);
  uniform_doc["onset"]["model"] = "uniform_center";
  run_outcome uniform = run_case(parsed(uniform_doc));
  ASSERT_EQ(with.status, solve_status::ok);
  ASSERT_EQ(without.status, solve_status::ok);
  ASSERT_EQ(uniform.status, solve_status::ok);
  const json& t = with.result["table"];
  const json& u = uniform.result["table"];
  EXPECT_EQ(without.result["table"]["columns"].size(), 17u);
  EXPECT_EQ(t["columns"].size(), 20u);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(t["rows"][k][col(t, "cl_prime_uniform")], u["rows"][k][col(u, "cl_prime")]);
    EXPECT_EQ(t["rows"][k][col(t, "cm_le_prime_uniform")], u["rows"][k][col(u, "cm_le_prime")]);
    EXPECT_EQ(t["rows"][k][col(t, "cm_c4_prime_uniform")], u["rows"][k][col(u, "cm_c4_prime")]);
    // The main columns do not depend on whether the comparison was asked for.
    EXPECT_EQ(t["rows"][k][col(t, "cl_prime")], without.result["table"]["rows"][k][col(t, "cl_prime")]);
    // JAWS-like strength: with shear against without differs little (Fig. 5.18).
    const double a = t["rows"][k][col(t, "cl_prime")].get<double>();
    const double b = t["rows"][k][col(t, "cl_prime_uniform")].get<double>();
    EXPECT_NEAR(a, b, 0.05 * std::abs(b));
  }
}

// A station where the wind equals the airspeed has no relative wind: that row
// fails, with null numbers, and the others are kept.
TEST(RunCase, FailedRowsAreNullNotNan) {
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "airspeed": 10,
              "field": {"type": "grid", "x0": -1000, "z0": 0, "dx": 1000, "dz": 1000, "nx": 3, "nz": 2,
                        "u": [0, 10, 20, 0, 10, 20], "w": [0, 0, 0, 0, 0, 0]}},
    "sweep": {"type": "flight", "x": [-500, 0], "altitudes": [100], "compare_uniform": true}})");
  run_outcome out = run_case(parsed(doc));
  EXPECT_EQ(out.status, solve_status::ok);
  EXPECT_EQ(out.rows, 2);
  EXPECT_EQ(out.failed_rows, 1);
  EXPECT_FALSE(out.converged);
  EXPECT_THAT(out.message, HasSubstr("1 of 2 rows failed"));
  expect_valid_result(out.result);
  const json& t = out.result["table"];
  const json& good = t["rows"][0];
  const json& bad = t["rows"][1];
  EXPECT_EQ(good[col(t, "status")], "ok");
  EXPECT_TRUE(good[col(t, "cl_prime")].is_number());
  EXPECT_EQ(bad[col(t, "status")], "bad_input");
  EXPECT_FALSE(bad[col(t, "message")].get<std::string>().empty());
  EXPECT_EQ(bad[col(t, "converged")], false);
  EXPECT_EQ(bad[col(t, "x")], 0.0);  // what identifies the row stays
  for (const char* c : {"wind_u", "wind_w", "local_speed", "flow_angle_deg", "cl_prime", "cm_le_prime",
                        "cm_c4_prime", "cl", "cd", "cm_le", "cm_c4", "cl_prime_uniform"})
    EXPECT_TRUE(bad[col(t, c)].is_null()) << c;
  // The same station alone fails as a station result, still schema-valid.
  json station = doc;
  station.erase("sweep");
  station["onset"]["station"] = {{"x", 0}, {"altitude", 100}};
  run_outcome s = run_case(parsed(station));
  EXPECT_EQ(s.status, solve_status::bad_input);
  EXPECT_FALSE(s.cl);
  expect_valid_result(s.result);
  EXPECT_TRUE(s.result["station"]["cl_prime"].is_null());
}

// In a sweep a row whose square leaves the grid fails with the reason, in
// the case's units; the rows inside are solved. With "edge" every row is.
TEST(RunCase, RowsWhoseSquareLeavesTheGridFailWithTheReason) {
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "kt"},
              "field": {"type": "grid", "x0": -2000, "z0": 0, "dx": 2000, "dz": 1000, "nx": 3, "nz": 2,
                        "u": [10, 0, -10, 10, 0, -10], "w": [0, -2, 0, 0, -2, 0]}},
    "sweep": {"type": "flight", "x": [0, 1900], "altitudes": [500], "compare_uniform": false}})");
  run_outcome out = run_case(parsed(doc));
  EXPECT_EQ(out.status, solve_status::ok) << out.message;
  EXPECT_EQ(out.failed_rows, 1);
  const json& t = out.result["table"];
  EXPECT_EQ(t["rows"][0][col(t, "status")], "ok");
  EXPECT_EQ(t["rows"][1][col(t, "status")], "bad_input");
  EXPECT_THAT(t["rows"][1][col(t, "message")].get<std::string>(),
              HasSubstr("(x = 1900 ft, altitude 500 ft, 250 ft each way at this attitude) reaches x = 2150 ft, "
                        "outside the wind field's grid (x from -2000 ft to 2000 ft"));
  // A polar at one station: the square turned by the attitude reaches further.
  json polar = doc;
  polar.erase("sweep");
  polar["onset"]["station"] = {{"x", 1740}, {"altitude", 500}};
  polar["sweep"] = {{"type", "polar"}, {"alpha_deg", {0, 4}}};
  out = run_case(parsed(polar));
  const json& pt = out.result["table"];
  EXPECT_EQ(pt["rows"][0][col(pt, "status")], "ok");  // 1740 + 250 < 2000
  EXPECT_EQ(pt["rows"][1][col(pt, "status")], "bad_input");  // 250 (cos 4 + sin 4) = 266.8 ft
  EXPECT_THAT(pt["rows"][1][col(pt, "message")].get<std::string>(), HasSubstr("266.83 ft each way"));
  doc["onset"]["extrapolation"] = "edge";
  out = run_case(parsed(doc));
  EXPECT_EQ(out.failed_rows, 0) << out.message;
}

TEST(RunCase, CancelStopsBetweenRows) {
  {
    std::atomic<bool> cancel{false};
    contract::run_control control;
    control.cancel = &cancel;
    control.progress = [&](int done, int) {
      if (done == 2) cancel = true;
    };
    run_outcome out = run_case(parsed(small_flight()), control);
    EXPECT_EQ(out.status, solve_status::canceled);
    expect_valid_result(out.result);
    EXPECT_EQ(out.result["status"], "canceled");
    const json& t = out.result["table"];
    ASSERT_EQ(t["rows"].size(), 6u);
    for (std::size_t k = 0; k < 6; ++k) {
      const json& row = t["rows"][k];
      EXPECT_EQ(row[col(t, "status")], k < 2 ? "ok" : "canceled") << k;
      EXPECT_EQ(row[col(t, "cl_prime")].is_number(), k < 2) << k;
    }
    EXPECT_EQ(out.failed_rows, 4);
  }
  {
    json doc = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"},
                               "sweep": {"type": "polar", "alpha_deg": {"from": 0, "to": 5, "step": 1}}})");
    std::atomic<bool> cancel{false};
    contract::run_control control;
    control.cancel = &cancel;
    control.progress = [&](int done, int) {
      if (done == 3) cancel = true;
    };
    run_outcome out = run_case(parsed(doc), control);
    EXPECT_EQ(out.status, solve_status::canceled);
    expect_valid_result(out.result);
    const json& t = out.result["table"];
    for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(t["rows"][k][7], k < 3 ? "ok" : "canceled") << k;
    EXPECT_TRUE(t["rows"][4][1].is_null());
  }
  {
    // Canceled before it starts: nothing is solved.
    std::atomic<bool> cancel{true};
    contract::run_control control;
    control.cancel = &cancel;
    run_outcome out = run_case(parsed(small_flight()), control);
    EXPECT_EQ(out.status, solve_status::canceled);
    EXPECT_EQ(out.failed_rows, 6);
  }
}

TEST(RunCase, ExampleSizedCrossingShowsTheLiftDrop) {
  // The shipped example's setting (microburst, V_air 100 m/s, alpha 0), fewer stations.
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "alpha_deg": 0, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "m/s"}, "airspeed": 100, "chord": 10},
    "sweep": {"type": "flight", "x": [-6000, 0, 6000], "altitudes": [750], "compare_uniform": false}})");
  run_outcome out = run_case(parsed(doc));
  ASSERT_EQ(out.status, solve_status::ok);
  const json& t = out.result["table"];
  const double edge = t["rows"][0][col(t, "cl_prime")].get<double>();
  const double centre = t["rows"][1][col(t, "cl_prime")].get<double>();
  const double drop = 1 - centre / edge;
  EXPECT_GT(drop, 0.2);
  EXPECT_LT(drop, 0.6);
  // Nose-up passing the centre: Cm_le' less negative there.
  EXPECT_GT(t["rows"][1][col(t, "cm_le_prime")].get<double>(), t["rows"][0][col(t, "cm_le_prime")].get<double>());
}

// ---------------------------------------------------------------- CSV

TEST(TableCsv, Rfc4180) {
  json table = json::parse(R"({"columns": ["a", "b, c", "d"], "units": {},
    "rows": [[1, 0.1, "plain"], [null, true, "with \"quotes\", and a comma"], [-2.5e-7, false, "two\nlines"]]})");
  EXPECT_EQ(contract::table_to_csv(table),
            "a,\"b, c\",d\r\n"
            "1,0.1,plain\r\n"
            ",true,\"with \"\"quotes\"\", and a comma\"\r\n"
            "-2.5e-07,false,\"two\nlines\"\r\n");
  // Numbers round-trip exactly.
  const double v = 0.1 + 0.2;
  json t2 = {{"columns", {"v"}}, {"rows", {{v}}}};
  const std::string text = contract::table_to_csv(t2);
  EXPECT_EQ(std::stod(text.substr(3)), v);
  EXPECT_LE(text.size() - 5, 17u + 2);
  for (const json& bad : {json(nullptr), json::object(), json::parse(R"({"columns": 3, "rows": []})")})
    EXPECT_EQ(contract::table_to_csv(bad), "");
}

TEST(TableCsv, FlightTableHasAHeaderAndOneLinePerRow) {
  run_outcome out = run_case(parsed(small_flight(false)));
  const std::string csv = contract::table_to_csv(out.result["table"]);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_EQ(csv.substr(0, csv.find("\r\n")),
            "altitude,station,x,wind_u,wind_w,local_speed,flow_angle_deg,cl_prime,cm_le_prime,cm_c4_prime,cl,cd,"
            "cm_le,cm_c4,converged,status,message");
  EXPECT_EQ(csv.find("nan"), std::string::npos);
}

}  // namespace
}  // namespace shearfoil::contract_test
