// parse_case for wind fields and sweeps: the wind_field onset (microburst,
// inline grid, stored field through a resolver), its units and defaults, and
// the sweeps (polar, flight). Errors name the field by JSON pointer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <variant>

#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/schema_check.hpp"

namespace shearfoil::contract_test {
namespace {

using json = nlohmann::json;
using contract::case_kind;
using contract::field_error;
using contract::parse_case;
using ::testing::HasSubstr;

constexpr double ft = 0.3048;
constexpr double kt = 1852.0 / 3600.0;

json wind_case() {
  return json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "wind_field"}})");
}

std::vector<field_error> errors_with(const json& patch, json doc = wind_case()) {
  doc.merge_patch(patch);
  return parse_case(doc).errors;
}

// A 3 x 2 grid document (as a stored field or inline).
json grid_members() {
  return json::parse(R"({"x0": -1000, "z0": 0, "dx": 1000, "dz": 500, "nx": 3, "nz": 2,
                         "u": [1, 2, 3, 4, 5, 6], "w": [0, -1, 0, 0, -2, 0]})");
}

TEST(WindCase, DefaultsFilledInSi) {
  auto p = parse_case(wind_case());
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_EQ(p.kind, case_kind::station);
  const json& o = p.normalized["onset"];
  EXPECT_EQ(o["units"], json::parse(R"({"length": "m", "speed": "m/s"})"));
  EXPECT_EQ(o["airspeed"], 100.0);
  EXPECT_EQ(o["chord"], 3.048);
  EXPECT_EQ(o["station"], json::parse(R"({"x": 0.0, "altitude": 76.2})"));
  EXPECT_EQ(o["direction"], "+x");
  EXPECT_EQ(o["interpolation"], "bilinear");
  EXPECT_EQ(o["model"], "rotational");
  EXPECT_EQ(o["field"], json::parse(R"({"type": "microburst", "radius": 1000.0, "max_outflow": 10.0,
      "max_outflow_altitude": 60.0, "outflow_depth": 200.0, "x_center": 0.0})"));
  EXPECT_EQ(p.normalized["domain"], json::parse(R"({"size": 50, "grid": 41, "center": [0, 0]})"));
  EXPECT_FALSE(p.normalized.contains("sweep"));

  ASSERT_TRUE(p.wind);
  const contract::wind_onset& w = *p.wind;
  EXPECT_DOUBLE_EQ(w.chord, 10 * ft);
  EXPECT_DOUBLE_EQ(w.airspeed, 100.0);
  EXPECT_DOUBLE_EQ(w.station.altitude, 250 * ft);
  EXPECT_EQ(w.direction, +1);
  EXPECT_EQ(w.rule, solver::interpolation::bilinear);
  EXPECT_EQ(w.model_kind, solver::station_model::rotational);
  ASSERT_TRUE(std::holds_alternative<solver::microburst>(*w.model));
  const auto& m = std::get<solver::microburst>(*w.model);
  const auto d = solver::default_microburst();
  EXPECT_DOUBLE_EQ(m.lambda, d.lambda);
  EXPECT_DOUBLE_EQ(m.epsilon, d.epsilon);
  EXPECT_DOUBLE_EQ(p.value->grid_domain.size, 50.0);
}

TEST(WindCase, DefaultsInFeetAndKnots) {
  auto p = parse_case(json::parse(R"({"airfoil": {"type": "joukowski"},
      "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "kt"}}})"));
  ASSERT_TRUE(p.value) << describe(p.errors);
  const json& o = p.normalized["onset"];
  EXPECT_EQ(o["chord"], 10.0);
  EXPECT_EQ(o["station"]["altitude"], 250.0);
  EXPECT_NEAR(o["airspeed"].get<double>(), 194.38444924406047, 1e-12);
  EXPECT_NEAR(o["field"]["radius"].get<double>(), 1000 / ft, 1e-9);
  EXPECT_NEAR(o["field"]["max_outflow"].get<double>(), 10 / kt, 1e-12);
  // Back in SI they are the defaults again (to rounding).
  const contract::wind_onset& w = *p.wind;
  EXPECT_NEAR(w.airspeed, 100.0, 1e-12);
  EXPECT_NEAR(w.chord, 3.048, 1e-15);
  const auto& m = std::get<solver::microburst>(*w.model);
  EXPECT_NEAR(m.lambda, solver::default_microburst().lambda, 1e-12 * m.lambda);
  EXPECT_NEAR(m.radius, 1000.0, 1e-9);
}

// The echoed case is a fixed point: parsed again it gives itself and the same SI numbers.
TEST(WindCase, NormalizedCaseIsAFixedPoint) {
  for (const char* text : {
           R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "wind_field"}})",
           R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "wind_field", "units": {"length": "ft", "speed": "kt"}},
               "sweep": {"type": "flight", "x": {"from": -3000, "to": 3000, "count": 7}, "altitudes": [250, 750]}})",
           R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"},
               "sweep": {"type": "polar", "alpha_deg": {"from": -4, "to": 12, "step": 1}}})"}) {
    auto p = parse_case(json::parse(text));
    ASSERT_TRUE(p.value) << text << describe(p.errors);
    auto q = parse_case(p.normalized);
    ASSERT_TRUE(q.value) << describe(q.errors);
    EXPECT_EQ(q.normalized, p.normalized);
    EXPECT_EQ(q.kind, p.kind);
    EXPECT_EQ(q.sweep.alphas_deg, p.sweep.alphas_deg);
    EXPECT_EQ(q.sweep.x, p.sweep.x);
    EXPECT_EQ(q.sweep.altitudes, p.sweep.altitudes);
    if (p.wind) {
      EXPECT_EQ(q.wind->airspeed, p.wind->airspeed);
      EXPECT_EQ(q.wind->chord, p.wind->chord);
      EXPECT_EQ(q.wind->station.altitude, p.wind->station.altitude);
    }
  }
}

TEST(WindCase, UnitConversionRoundTrips) {
  // Every physical value of the onset in ft and kt equals the same case in m and m/s.
  json imperial = json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "wind_field",
      "units": {"length": "ft", "speed": "kt"}, "airspeed": 200, "chord": 12,
      "station": {"x": -1500, "altitude": 800},
      "field": {"type": "microburst", "radius": 3000, "max_outflow": 25, "max_outflow_altitude": 150,
                "outflow_depth": 700, "x_center": 100}},
      "sweep": {"type": "flight", "x": [-1000, 0, 1000], "altitudes": [500]}})");
  json metric = imperial;
  metric["onset"]["units"] = {{"length", "m"}, {"speed", "m/s"}};
  for (const char* k : {"chord"}) metric["onset"][k] = imperial["onset"][k].get<double>() * ft;
  metric["onset"]["airspeed"] = 200 * kt;
  metric["onset"]["station"] = {{"x", -1500 * ft}, {"altitude", 800 * ft}};
  json& f = metric["onset"]["field"];
  for (const char* k : {"radius", "max_outflow_altitude", "outflow_depth", "x_center"})
    f[k] = imperial["onset"]["field"][k].get<double>() * ft;
  f["max_outflow"] = 25 * kt;
  metric["sweep"]["x"] = {-1000 * ft, 0.0, 1000 * ft};
  metric["sweep"]["altitudes"] = {500 * ft};
  auto a = parse_case(imperial), b = parse_case(metric);
  ASSERT_TRUE(a.value && b.value) << describe(a.errors) << describe(b.errors);
  auto close = [](double x, double y) { EXPECT_NEAR(x, y, 1e-12 * std::max(1.0, std::abs(y))); };
  close(a.wind->airspeed, b.wind->airspeed);
  close(a.wind->chord, b.wind->chord);
  close(a.wind->station.x, b.wind->station.x);
  close(a.wind->station.altitude, b.wind->station.altitude);
  for (std::size_t i = 0; i < 3; ++i) close(a.sweep.x[i], b.sweep.x[i]);
  close(a.sweep.altitudes[0], b.sweep.altitudes[0]);
  const auto& ma = std::get<solver::microburst>(*a.wind->model);
  const auto& mb = std::get<solver::microburst>(*b.wind->model);
  close(ma.lambda, mb.lambda);
  close(ma.radius, mb.radius);
  close(ma.epsilon, mb.epsilon);
  close(ma.z_star, mb.z_star);
  close(ma.x_center, mb.x_center);
  // The table echoes the case's own numbers.
  EXPECT_EQ(a.sweep.x_given, (std::vector<double>{-1000, 0, 1000}));
  EXPECT_EQ(a.sweep.altitudes_given, std::vector<double>{500});
  // And the peak outflow of the converted model is the asked 25 kt.
  const double peak = ma.radial(solver::microburst_peak_radius_ratio() * ma.radius, 150 * ft);
  EXPECT_NEAR(peak / kt, 25.0, 1e-6);
}

TEST(WindCase, InlineGridInTheOnsetUnits) {
  json doc = wind_case();
  json field = grid_members();
  field["type"] = "grid";
  doc["onset"]["field"] = field;
  doc["onset"]["units"] = {{"length", "ft"}, {"speed", "ft/s"}};
  auto p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  const auto& g = std::get<solver::gridded_wind>(*p.wind->model);
  EXPECT_DOUBLE_EQ(g.x0, -1000 * ft);
  EXPECT_DOUBLE_EQ(g.dz, 500 * ft);
  EXPECT_DOUBLE_EQ(g.u[5], 6 * ft);
  EXPECT_DOUBLE_EQ(g.w[4], -2 * ft);
  EXPECT_EQ(p.normalized["onset"]["field"]["u"].size(), 6u);
}

TEST(WindCase, StoredFieldsThroughTheResolver) {
  json doc = wind_case();
  doc["onset"]["field"] = {{"type", "stored"}, {"id", "wf_42"}};
  // Without a resolver (the CLI): named, at the id.
  expect_one_error(parse_case(doc).errors, "/onset/field/id", "stored wind fields need the service");
  // Unknown id.
  int calls = 0;
  auto none = [&](const std::string&) -> std::optional<json> {
    ++calls;
    return std::nullopt;
  };
  expect_one_error(parse_case(doc, none).errors, "/onset/field/id", "no wind field with this id");
  EXPECT_EQ(calls, 1);
  // A stored field keeps its own units (kt, ft), whatever the onset's are.
  json stored = grid_members();
  stored["name"] = "stored";
  stored["units"] = {{"length", "ft"}, {"speed", "kt"}};
  stored["id"] = "wf_42";
  stored["created_at"] = "2024-01-01T00:00:00Z";
  std::string asked;
  auto found = [&](const std::string& id) -> std::optional<json> {
    asked = id;
    return stored;
  };
  auto p = parse_case(doc, found);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_EQ(asked, "wf_42");
  EXPECT_EQ(p.normalized["onset"]["field"], json::parse(R"({"type": "stored", "id": "wf_42"})"));
  const auto& g = std::get<solver::gridded_wind>(*p.wind->model);
  EXPECT_DOUBLE_EQ(g.x0, -1000 * ft);
  EXPECT_DOUBLE_EQ(g.u[2], 3 * kt);
  // A broken stored document or a throwing resolver: an error, not a crash.
  auto broken = [](const std::string&) -> std::optional<json> { return json::parse(R"({"nx": 2})"); };
  expect_one_error(parse_case(doc, broken).errors, "/onset/field/id", "not usable");
  auto throwing = [](const std::string&) -> std::optional<json> { throw std::runtime_error("database locked"); };
  expect_one_error(parse_case(doc, throwing).errors, "/onset/field/id", "database locked");
}

TEST(WindCase, ErrorsNameTheField) {
  json grid = grid_members();
  grid["type"] = "grid";
  json short_u = grid;
  short_u["u"].erase(5);
  expect_one_error(errors_with({{"onset", {{"field", short_u}}}}), "/onset/field/u",
                   "expected 6 values (nx*nz), found 5");
  json bad_w = grid;
  bad_w["w"][3] = "calm";
  expect_one_error(errors_with({{"onset", {{"field", bad_w}}}}), "/onset/field/w/3", "");
  json too_big = grid;
  too_big["nx"] = 1000;
  too_big["nz"] = 1000;
  expect_one_error(errors_with({{"onset", {{"field", too_big}}}}), "/onset/field/nx", "at most 250000");
  json one_row = grid;
  one_row["nz"] = 1;
  expect_one_error(errors_with({{"onset", {{"field", one_row}}}}), "/onset/field/nz", "");
  json no_dx = grid;
  no_dx.erase("dx");
  expect_one_error(errors_with({{"onset", {{"field", no_dx}}}}), "/onset/field/dx", "is required");

  expect_one_error(errors_with({{"onset", {{"field", {{"type", "microburst"}, {"max_outflow_altitude", 300}}}}}}),
                   "/onset/field/max_outflow_altitude", "must be below outflow_depth (200)");
  expect_one_error(errors_with({{"onset", {{"field", {{"type", "microburst"}, {"radius", 0}}}}}}),
                   "/onset/field/radius", "must be > 0");
  expect_one_error(errors_with({{"onset", {{"field", {{"type", "tornado"}}}}}}), "/onset/field/type",
                   "must be one of microburst, grid, stored");
  expect_one_error(errors_with({{"onset", {{"airspeed", -5}}}}), "/onset/airspeed", "must be > 0");
  expect_one_error(errors_with({{"onset", {{"units", {{"speed", "mph"}}}}}}), "/onset/units/speed",
                   "must be one of m/s, ft/s, kt");
  expect_one_error(errors_with({{"onset", {{"direction", "north"}}}}), "/onset/direction", "+x");
  expect_one_error(errors_with({{"onset", {{"model", "linear"}}}}), "/onset/model", "rotational");
  expect_one_error(errors_with({{"onset", {{"station", {{"altitude", -10}}}}}}), "/onset/station/altitude", "");
  expect_one_error(errors_with({{"onset", {{"sation", json::object()}}}}), "/onset/sation", "did you mean 'station'");
  expect_one_error(errors_with({{"draft", {{"type", "uniform"}, {"speed", 1}}}}), "/draft",
                   "not allowed with a wind_field onset");
}

// A gridded field has no winds outside its grid: a station outside it is a
// 422 at the station's pointer, in the case's units, unless extrapolation is
// "edge"; the square below the ground likewise, for any field.
TEST(WindCase, StationsOutsideTheGridOrSquaresBelowTheGroundAreRefused) {
  // The grid of the sample in ft: x -6000..6000, altitude 0..2000.
  json field = json::parse(R"({"type": "grid", "x0": -6000, "z0": 0, "dx": 6000, "dz": 2000, "nx": 3, "nz": 2,
                              "u": [1, 2, 3, 4, 5, 6], "w": [0, 0, 0, 0, 0, 0]})");
  json doc = wind_case();
  doc["onset"]["field"] = field;
  doc["onset"]["units"] = {{"length", "ft"}, {"speed", "kt"}};
  doc["onset"]["station"] = {{"x", -60000}, {"altitude", 1000}};
  expect_one_error(parse_case(doc).errors, "/onset/station/x",
                   "x = -60000 ft is outside the wind field's grid (x from -6000 ft to 6000 ft)");
  EXPECT_THAT(parse_case(doc).errors[0].message, HasSubstr("/onset/extrapolation"));
  doc["onset"]["station"] = {{"x", 0}, {"altitude", 2500}};
  expect_one_error(parse_case(doc).errors, "/onset/station/altitude",
                   "altitude 2500 ft is outside the wind field's grid (altitude from 0 ft to 2000 ft)");
  // Opting in holds the edge winds: the case parses.
  doc["onset"]["extrapolation"] = "edge";
  auto p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_TRUE(p.wind->extrapolate);
  doc["onset"].erase("extrapolation");
  EXPECT_EQ(parse_case(wind_case()).normalized["onset"]["extrapolation"], "none");

  // Inside, but the 50-chord square (250 ft each way with the 10 ft chord)
  // reaches past the grid's end: 422 at /domain/size for a single station.
  doc["onset"]["station"] = {{"x", 5900}, {"altitude", 1000}};
  expect_one_error(parse_case(doc).errors, "/domain/size", "reaches x = 6150 ft, outside the wind field's grid");
  doc["domain"] = {{"size", 10}};
  EXPECT_TRUE(parse_case(doc).value) << describe(parse_case(doc).errors);
  doc.erase("domain");

  // Below the ground, in the case's units (ft), for the microburst too.
  json low = wind_case();
  low["onset"]["units"] = {{"length", "ft"}, {"speed", "kt"}};
  low["onset"]["station"] = {{"altitude", 100}};
  expect_one_error(parse_case(low).errors, "/onset/station/altitude",
                   "the computational square reaches 150 ft below the ground at altitude 100 ft (its lower edge "
                   "is 250 ft below the station");
  low["onset"]["units"] = {{"length", "m"}, {"speed", "m/s"}};
  low["onset"]["station"] = {{"altitude", 30}};
  expect_one_error(parse_case(low).errors, "/onset/station/altitude",
                   "reaches 46.2 m below the ground at altitude 30 m");

  // A flight: each point of the path, at its pointer.
  json flight = doc;
  flight["onset"].erase("station");
  flight["sweep"] = {{"type", "flight"}, {"x", {{"from", -5000}, {"to", 8000}, {"count", 5}}},
                     {"altitudes", {500, 100, 2100}}};
  auto e = parse_case(flight).errors;
  ASSERT_EQ(e.size(), 3u) << describe(e);
  EXPECT_EQ(e[0].pointer, "/sweep/altitudes/1");
  EXPECT_THAT(e[0].message, HasSubstr("150 ft below the ground"));
  EXPECT_EQ(e[1].pointer, "/sweep/altitudes/2");
  EXPECT_THAT(e[1].message, HasSubstr("altitude 2100 ft is outside"));
  EXPECT_EQ(e[2].pointer, "/sweep/x/to");
  EXPECT_THAT(e[2].message, HasSubstr("x = 8000 ft is outside"));
  flight["sweep"]["x"] = {-5000, 0, 7000};
  flight["sweep"]["altitudes"] = {500};
  expect_one_error(parse_case(flight).errors, "/sweep/x/2", "x = 7000 ft is outside");
}

TEST(WindCase, SolverMessagesBecomePointers) {
  EXPECT_EQ(contract::pointer_message("domain.size: must be > 0"), "/domain/size: must be > 0");
  EXPECT_EQ(contract::pointer_message("station: local wind gives alpha_deg: must be finite, |alpha| <= 90"),
            "/onset/station: local wind gives /alpha_deg: must be finite, |alpha| <= 90");
  EXPECT_EQ(contract::pointer_message("microburst.radius: must be > 0"), "/onset/field/radius: must be > 0");
  EXPECT_EQ(contract::pointer_message("wind_field.dx: must be > 0"), "/onset/field: must be > 0");
  EXPECT_EQ(contract::pointer_message("chord: must be > 0 (m)"), "/onset/chord: must be > 0 (m)");
  EXPECT_EQ(contract::pointer_message("not converged after 100 iterations"), "not converged after 100 iterations");
  EXPECT_EQ(contract::pointer_message(""), "");
}

TEST(Sweep, PolarAngles) {
  json doc = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"}})");
  doc["sweep"] = json::parse(R"({"type": "polar", "alpha_deg": {"from": -4, "to": 12, "step": 1}})");
  auto p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_EQ(p.kind, case_kind::polar);
  ASSERT_EQ(p.sweep.alphas_deg.size(), 17u);
  EXPECT_EQ(p.sweep.alphas_deg.front(), -4.0);
  EXPECT_EQ(p.sweep.alphas_deg.back(), 12.0);
  // 0.1 steps: the end lands on a step only to rounding and is included, exactly.
  doc["sweep"]["alpha_deg"] = {{"from", 0}, {"to", 1}, {"step", 0.1}};
  p = parse_case(doc);
  ASSERT_EQ(p.sweep.alphas_deg.size(), 11u);
  EXPECT_EQ(p.sweep.alphas_deg.back(), 1.0);
  // An end between steps is not.
  doc["sweep"]["alpha_deg"] = {{"from", 0}, {"to", 1}, {"step", 0.3}};
  p = parse_case(doc);
  EXPECT_EQ(p.sweep.alphas_deg.size(), 4u);
  EXPECT_DOUBLE_EQ(p.sweep.alphas_deg.back(), 0.9);
  // to < from descends by the step's magnitude, the end included the same way.
  doc["sweep"]["alpha_deg"] = {{"from", 5}, {"to", 1}, {"step", 1}};
  p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_EQ(p.sweep.alphas_deg, (std::vector<double>{5, 4, 3, 2, 1}));
  doc["sweep"]["alpha_deg"] = {{"from", 1}, {"to", 0}, {"step", 0.3}};
  p = parse_case(doc);
  ASSERT_EQ(p.sweep.alphas_deg.size(), 4u);
  EXPECT_NEAR(p.sweep.alphas_deg.back(), 0.1, 1e-15);  // 1 - 3 * 0.3, to round-off
  // A list, in the given order.
  doc["sweep"]["alpha_deg"] = {5, -2, 0};
  p = parse_case(doc);
  EXPECT_EQ(p.sweep.alphas_deg, (std::vector<double>{5, -2, 0}));
  // 721 angles is the limit.
  doc["sweep"]["alpha_deg"] = {{"from", -30}, {"to", 30}, {"step", 60.0 / 720}};
  EXPECT_EQ(parse_case(doc).sweep.alphas_deg.size(), 721u);
  // A polar of a wind field: allowed.
  json wind = wind_case();
  wind["sweep"] = json::parse(R"({"type": "polar", "alpha_deg": [0, 5]})");
  p = parse_case(wind);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_EQ(p.kind, case_kind::polar);
  EXPECT_TRUE(p.wind);
}

TEST(Sweep, PolarErrors) {
  json doc = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"}})");
  auto with = [&](const json& sweep) {
    json d = doc;
    d["sweep"] = sweep;
    return parse_case(d).errors;
  };
  expect_one_error(with(json::parse(R"({"type": "polar", "alpha_deg": {"from": -30, "to": 30, "step": 0.05}})")),
                   "/sweep/alpha_deg/step", "gives 1201 angles from -30 to 30; at most 721");
  expect_one_error(with(json::parse(R"({"type": "polar", "alpha_deg": {"from": 30, "to": -30, "step": 0.05}})")),
                   "/sweep/alpha_deg/step", "gives 1201 angles from 30 to -30; at most 721");
  expect_one_error(with(json::parse(R"({"type": "polar", "alpha_deg": {"from": 0, "to": 1, "step": 0}})")),
                   "/sweep/alpha_deg/step", "must be > 0");
  expect_one_error(with(json::parse(R"({"type": "polar", "alpha_deg": [0, 31]})")), "/sweep/alpha_deg/1",
                   "between -30 and 30");
  expect_one_error(with(json::parse(R"({"type": "polar", "alpha_deg": []})")), "/sweep/alpha_deg", "");
  expect_one_error(with(json::parse(R"({"type": "polar"})")), "/sweep/alpha_deg", "is required");
  expect_one_error(with(json::parse(R"({"type": "polr", "alpha_deg": [1]})")), "/sweep/type",
                   "must be one of polar, flight");
  expect_one_error(with(json::parse(R"({"type": "polar", "alpha_deg": [1], "extra": 1})")), "/sweep/extra",
                   "unknown property");
  // A flight without a wind field: named at /sweep/type.
  expect_one_error(with(json::parse(R"({"type": "flight", "x": [0], "altitudes": [100]})")), "/sweep/type",
                   "a flight sweep needs a wind_field onset");
}

TEST(Sweep, FlightPath) {
  json doc = wind_case();
  doc["onset"]["units"] = {{"length", "ft"}};
  doc["sweep"] = json::parse(R"({"type": "flight", "x": {"from": -3000, "to": 3000, "count": 25},
                                 "altitudes": [250, 750, 1250, 1750]})");
  auto p = parse_case(doc);
  ASSERT_TRUE(p.value) << describe(p.errors);
  EXPECT_EQ(p.kind, case_kind::flight);
  ASSERT_EQ(p.sweep.x.size(), 25u);
  EXPECT_EQ(p.sweep.x_given.front(), -3000.0);
  EXPECT_EQ(p.sweep.x_given[12], 0.0);
  EXPECT_EQ(p.sweep.x_given.back(), 3000.0);
  EXPECT_DOUBLE_EQ(p.sweep.x[1], -2750 * ft);
  EXPECT_DOUBLE_EQ(p.sweep.altitudes[3], 1750 * ft);
  EXPECT_TRUE(p.sweep.compare_uniform);
  EXPECT_EQ(p.normalized["sweep"]["compare_uniform"], true);

  auto with = [&](const json& sweep) {
    json d = wind_case();
    d["sweep"] = sweep;
    return parse_case(d).errors;
  };
  expect_one_error(with(json::parse(R"({"type": "flight", "x": {"from": 0, "to": 1, "count": 1000},
                                        "altitudes": [1, 2, 3]})")),
                   "/sweep", "at most 2000 stations x altitudes in all (1000 x 3 = 3000)");
  expect_one_error(with(json::parse(R"({"type": "flight", "x": {"from": 0, "to": 1}, "altitudes": [1]})")),
                   "/sweep/x/count", "is required");
  expect_one_error(with(json::parse(R"({"type": "flight", "x": [0], "altitudes": [-1]})")),
                   "/sweep/altitudes/0", "");
  expect_one_error(with(json::parse(R"({"type": "flight", "x": [0]})")), "/sweep/altitudes", "is required");
  expect_one_error(with(json::parse(R"({"type": "flight", "x": [0], "altitudes": [1], "compare_uniform": 1})")),
                   "/sweep/compare_uniform", "true or false");
}

}  // namespace
}  // namespace shearfoil::contract_test
