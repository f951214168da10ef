// The `shearfoil` command line, run as a subprocess (the real built binary,
// SHEARFOIL_EXE) on case files in a temporary directory and on standard input:
// exit codes, exactly one line on stderr for bad input, and result JSON on
// stdout that validates against schema/result.schema.json.
//
// Tests that need the real solver skip themselves while solve() is still the
// scaffold that answers "solver not yet implemented"; once the solver lands
// they run and assert numbers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "contract/assets.hpp"
#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/result_json.hpp"
#include "contract/run_case.hpp"
#include "contract/schema_check.hpp"
#include "contract/wind_field.hpp"

#ifndef SHEARFOIL_EXE
#error "SHEARFOIL_EXE must name the shearfoil executable"
#endif

namespace shearfoil::contract_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

struct run_result {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "shearfoil-cli-XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `text` to a file in the temporary directory and returns its path.
  static std::string write(const std::string& name, const std::string& text) {
    fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  // Runs shearfoil with `args` (already quoted as needed), stdin from
  // `stdin_path` (or /dev/null).
  static run_result run(const std::string& args, const std::string& stdin_path = "/dev/null") {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    std::string command = quote(SHEARFOIL_EXE) + " " + args + " < " + quote(stdin_path) + " > " +
                          quote(out.string()) + " 2> " + quote(err.string());
    int status = std::system(command.c_str());
    run_result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  static run_result solve(const json& c, const std::string& flags = "") {
    return run("solve " + flags + (flags.empty() ? "" : " ") + quote(write("case.json", c.dump())));
  }

  static fs::path dir_;
};
fs::path Cli::dir_;

bool one_line(const std::string& s) {
  return !s.empty() && s.back() == '\n' && s.find('\n') == s.size() - 1;
}

std::string describe(const std::vector<contract::field_error>& errors) {
  std::string out;
  for (const auto& e : errors) out += "[" + e.pointer + ": " + e.message + "] ";
  return out;
}

// The result printed on stdout: one JSON document, valid against the schema.
json parse_result(const run_result& r) {
  json j = json::parse(r.out);  // throws (fails the test) if not JSON
  auto errors = contract::check_against_schema("schema/result.schema.json", j);
  EXPECT_TRUE(errors.empty()) << describe(errors);
  return j;
}

// ---------------------------------------------------------------- commands

TEST_F(Cli, Version) {
  auto r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "shearfoil " + std::string(contract::version()) + "\n");
}

TEST_F(Cli, Help) {
  auto r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("solve"));
  EXPECT_THAT(r.out, HasSubstr("schema case|result"));
  EXPECT_THAT(r.out, HasSubstr("serve"));
}

TEST_F(Cli, NoArgumentsOrUnknownCommand) {
  auto r = run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("usage"));
  r = run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_THAT(r.err, HasSubstr("unknown command 'frobnicate'"));
}

TEST_F(Cli, SchemaPrintsTheEmbeddedSchemas) {
  for (const char* which : {"case", "result"}) {
    auto r = run(std::string("schema ") + which);
    EXPECT_EQ(r.code, 0);
    auto asset = contract::find_asset(std::string("schema/") + which + ".schema.json");
    ASSERT_TRUE(asset);
    EXPECT_EQ(json::parse(r.out), json::parse(*asset));
  }
  auto r = run("schema job");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
}

TEST_F(Cli, SolveUsageErrors) {
  for (const char* args : {"solve", "solve a.json b.json", "solve --fast x.json"}) {
    auto r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_TRUE(one_line(r.err)) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

// ---------------------------------------------------------------- bad input: exit 2, one line

struct bad_case {
  const char* what;
  const char* patch;     // merged into the minimal case
  const char* expected;  // the whole stderr line, without the newline
};

TEST_F(Cli, BadInputIsOneLineNamingFieldAndRule) {
  const bad_case cases[] = {
      {"unknown airfoil type", R"({"airfoil": {"type": "naca6"}})",
       "shearfoil: invalid case: /airfoil/type: must be one of naca4, naca5, joukowski, coordinates"},
      {"unknown onset type", R"({"onset": {"type": "vortex"}})",
       "shearfoil: invalid case: /onset/type: must be one of uniform, linear_shear, gaussian, wind_field"},
      {"odd panels", R"({"panels": 101})",
       "shearfoil: invalid case: /panels: must be an even integer between 4 and 2000"},
      {"absurd panels", R"({"panels": 1000000000})",
       "shearfoil: invalid case: /panels: must be an even integer between 4 and 2000"},
      {"RCP at 0.5", R"({"control_point": 0.5})", "shearfoil: invalid case: /control_point: must be > 0.5 and < 1"},
      {"negative speed", R"({"onset": {"speed": -10}})",
       "shearfoil: invalid case: /onset/speed: must be > 0 and ≤ 10000"},
      {"grid too large", R"({"domain": {"grid": 641}})",
       "shearfoil: invalid case: /domain/grid: must be an integer between 5 and 321"},
      {"missing airfoil", R"({"airfoil": null})", "shearfoil: invalid case: /airfoil: is required"},
      {"unknown property", R"({"panles": 100})",
       "shearfoil: invalid case: /panles: unknown property 'panles' (did you mean 'panels'?)"},
      {"wrong type", R"({"alpha_deg": "4"})",
       "shearfoil: invalid case: /alpha_deg: must be a number between -30 and 30"},
      {"two errors", R"({"alpha_deg": 40, "panels": 7})",
       "shearfoil: invalid case: /alpha_deg: must be between -30 and 30 (and 1 more)"},
      {"bad .dat", R"({"airfoil": {"type": "coordinates", "code": null, "dat": "x\n1 0\n0 0\n0.5 zero\n"}})",
       "shearfoil: invalid case: /airfoil/dat: line 4: expected two numbers, found \"0.5 zero\""},
  };
  for (const auto& c : cases) {
    json doc = minimal_case();
    doc.merge_patch(json::parse(c.patch));
    auto r = solve(doc);
    EXPECT_EQ(r.code, 2) << c.what;
    EXPECT_EQ(r.out, "") << c.what;
    EXPECT_TRUE(one_line(r.err)) << c.what << ": " << r.err;
    EXPECT_EQ(r.err, std::string(c.expected) + "\n") << c.what;
  }
}

TEST_F(Cli, BadInputOnStandardInput) {
  auto path = write("stdin.json", R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"},
                                      "panels": 3})");
  auto r = run("solve -", path);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "shearfoil: invalid case: /panels: must be an even integer between 4 and 2000\n");
}

TEST_F(Cli, MalformedJsonNamesTheByteOffset) {
  auto r = run("solve " + quote(write("bad.json", "{\"airfoil\": {\"type\": \"naca4\",, }")));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_THAT(r.err, StartsWith("shearfoil: malformed JSON in "));
  EXPECT_THAT(r.err, HasSubstr("at byte 30:"));  // 1-based: the second comma

  r = run("solve -", write("empty.json", ""));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_THAT(r.err, HasSubstr("malformed JSON in standard input at byte"));

  r = run("solve " + quote(write("trailing.json", minimal_case().dump() + " x")));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
}

TEST_F(Cli, UnreadableFile) {
  auto r = run("solve " + quote((dir_ / "no-such-case.json").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cannot read"));
  EXPECT_THAT(r.err, HasSubstr("No such file or directory"));

  r = run("solve " + quote(dir_.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;

  // A newline in the file name does not break the one-line rule.
  r = run("solve " + quote((dir_ / "two\nlines.json").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
}

// ---------------------------------------------------------------- real solves (need the solver)

TEST_F(Cli, UniformNaca0012AtZeroHasNoLift) {
  json c = minimal_case();
  auto r = solve(c);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  json j = parse_result(r);
  EXPECT_LT(std::abs(j["cl"].get<double>()), 1e-3);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_EQ(j["case"], contract::parse_case(c).normalized);
  EXPECT_EQ(j["panels"]["x"].size(), 100u);
  EXPECT_EQ(j["panels"]["nodes_x"].size(), 101u);
  EXPECT_FALSE(j.contains("field"));
}

TEST_F(Cli, UniformNaca2412AtFourDegrees) {
  json c = json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"}, "alpha_deg": 4,
                           "onset": {"type": "uniform", "speed": 1}})");
  auto r = solve(c);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  EXPECT_GT(j["cl"].get<double>(), 0.6);
  EXPECT_LT(j["cl"].get<double>(), 0.75);
  EXPECT_LT(j["zero_lift_angle_deg"].get<double>(), 0.0);

  // The same case on standard input gives the same bytes; --pretty the same JSON.
  auto s = run("solve -", write("stdin-2412.json", c.dump()));
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(s.out, r.out);
  auto p = solve(c, "--pretty");
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_GT(std::count(p.out.begin(), p.out.end(), '\n'), 10);
  EXPECT_EQ(json::parse(p.out), j);
}

// --summary: one line whose numbers are the full result's, bit for bit
// (shortest round-trip form); --cp-csv: the surface arrays, one row per
// control point. Both refuse a sweep, as --table refuses a single case.
TEST_F(Cli, SummaryAndCpCsvForASingleCase) {
  json c = json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"}, "alpha_deg": 4,
                           "onset": {"type": "uniform", "speed": 1}, "upper_panels": 30, "lower_panels": 30})");
  auto full = solve(c);
  ASSERT_EQ(full.code, 0) << full.err;
  json j = parse_result(full);

  auto s = solve(c, "--summary");
  ASSERT_EQ(s.code, 0) << s.err;
  ASSERT_TRUE(one_line(s.out)) << s.out;
  std::map<std::string, json> fields;
  std::istringstream words(s.out);
  for (std::string w; words >> w;) {
    auto eq = w.find('=');
    ASSERT_NE(eq, std::string::npos) << w;
    fields[w.substr(0, eq)] = json::parse(w.substr(eq + 1));
  }
  ASSERT_EQ(fields.size(), 6u) << s.out;
  for (const char* key : {"cl", "cd", "cm_le", "cm_c4", "converged", "iterations"}) EXPECT_EQ(fields[key], j[key]) << key;

  auto p = solve(c, "--cp-csv");
  ASSERT_EQ(p.code, 0) << p.err;
  std::istringstream lines(p.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.substr(0, 14), "surface,x,y,cp");
  std::map<std::string, std::vector<std::array<double, 3>>> rows;
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::istringstream cells(line);
    std::string surface, x, y, cp;
    std::getline(cells, surface, ',');
    std::getline(cells, x, ',');
    std::getline(cells, y, ',');
    std::getline(cells, cp, ',');
    rows[surface].push_back({std::stod(x), std::stod(y), std::stod(cp)});
  }
  for (const char* side : {"upper", "lower"}) {
    const json& arrays = j["surface"][side];
    ASSERT_EQ(rows[side].size(), arrays["cp"].size()) << side;
    ASSERT_EQ(rows[side].size(), 30u) << side;
    for (std::size_t i = 0; i < rows[side].size(); ++i) {
      EXPECT_EQ(rows[side][i][0], arrays["x"][i].get<double>());
      EXPECT_EQ(rows[side][i][1], arrays["y"][i].get<double>());
      EXPECT_EQ(rows[side][i][2], arrays["cp"][i].get<double>());
    }
  }

  json polar = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"},
    "sweep": {"type": "polar", "alpha_deg": {"from": 0, "to": 1, "step": 1}}})");
  for (const char* flag : {"--summary", "--cp-csv"}) {
    auto r = solve(polar, flag);
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_THAT(r.err, HasSubstr("needs a single case"));
  }
  auto both = solve(c, "--summary --cp-csv");
  EXPECT_EQ(both.code, 2);
  EXPECT_TRUE(one_line(both.err)) << both.err;
}

TEST_F(Cli, LinearShear) {
  json c = json::parse(R"({"airfoil": {"type": "joukowski"}, "alpha_deg": 4,
                           "onset": {"type": "linear_shear", "speed": 1, "shear": 0.2}})");
  auto r = solve(c);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  EXPECT_TRUE(std::isfinite(j["cl"].get<double>()));
  EXPECT_GT(j["cl"].get<double>(), 0.0);
  EXPECT_EQ(j["status"], "ok");
}

TEST_F(Cli, GaussianJetOnASmallGrid) {
  json c = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "alpha_deg": 4,
                           "onset": {"type": "gaussian", "speed": 1, "amplitude": 0.5, "width": 1},
                           "domain": {"grid": 21}, "output": {"field": true}})");
  auto r = solve(c);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  EXPECT_TRUE(std::isfinite(j["cl"].get<double>()));
  EXPECT_GT(j["iterations"].get<int>(), 0);
  // One residual per iteration after the first (the first has no predecessor).
  EXPECT_LE(j["residual_history"].size(), j["iterations"].get<std::size_t>());
  EXPECT_GE(j["residual_history"].size() + 1, j["iterations"].get<std::size_t>());
  ASSERT_TRUE(j.contains("field"));
  EXPECT_EQ(j["field"]["n"], 21);
  EXPECT_EQ(j["field"]["x"].size(), 441u);
  EXPECT_EQ(j["field"]["inside"].size(), 441u);
}

TEST_F(Cli, DraftOverAHeadwind) {
  json c = json::parse(R"({"airfoil": {"type": "naca4", "code": "2412"},
                           "onset": {"type": "uniform", "speed": 1},
                           "draft": {"type": "cosine", "speed": 0.1, "direction": "down"},
                           "domain": {"grid": 21}})");
  auto r = solve(c);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  EXPECT_TRUE(std::isfinite(j["cl"].get<double>()));
  EXPECT_EQ(j["case"]["draft"]["type"], "cosine");
}

TEST_F(Cli, UserCoordinatesFromDatText) {
  json c = {{"airfoil", {{"type", "coordinates"}, {"dat", small_lednicer_dat()}}},
            {"onset", {{"type", "uniform"}}},
            {"panels", 40}};
  auto r = solve(c);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  EXPECT_LT(std::abs(j["cl"].get<double>()), 0.05);  // a symmetric section at 0 degrees
}

// A valid case the solver cannot panel: exit 3, one line, the result on stdout.
TEST_F(Cli, SolverFailureExitsThreeWithTheResult) {
  json c = {{"airfoil", {{"type", "coordinates"}, {"points", {{1, 0}, {0.5, 0}, {0, 0}, {0.5, 0}, {1, 0}}}}},
            {"onset", {{"type", "uniform"}}}};
  auto r = solve(c);
  ASSERT_EQ(r.code, 3) << r.err << r.out.substr(0, 200);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_THAT(r.err, StartsWith("shearfoil: solver failed: "));
  json j = parse_result(r);
  EXPECT_THAT(j["status"].get<std::string>(), ::testing::AnyOf("bad_geometry", "singular"));
}

// ---------------------------------------------------------------- wind fields and sweeps

TEST_F(Cli, WindFieldCasesThatNeedTheService) {
  json stored = json::parse(R"({"airfoil": {"type": "joukowski"},
    "onset": {"type": "wind_field", "field": {"type": "stored", "id": "wf_abc"}}})");
  auto r = solve(stored);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "shearfoil: invalid case: /onset/field/id: stored wind fields need the service\n");
  json flight = json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "uniform"},
    "sweep": {"type": "flight", "x": [0], "altitudes": [100]}})");
  r = solve(flight);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "shearfoil: invalid case: /sweep/type: a flight sweep needs a wind_field onset\n");
  json grid = json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "wind_field",
    "field": {"type": "grid", "x0": 0, "z0": 0, "dx": 1, "dz": 1, "nx": 3, "nz": 3,
              "u": [0, 0, 0, 0, 0, 0, 0, 0], "w": [0, 0, 0, 0, 0, 0, 0, 0, 0]}}})");
  r = solve(grid);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "shearfoil: invalid case: /onset/field/u: expected 9 values (nx*nz), found 8\n");
}

TEST_F(Cli, PolarPrintsASweepResultAndItsTable) {
  json polar = json::parse(R"({"airfoil": {"type": "naca4", "code": "0012"}, "onset": {"type": "uniform"},
    "sweep": {"type": "polar", "alpha_deg": {"from": -2, "to": 2, "step": 1}}})");
  auto r = solve(polar);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  json j = parse_result(r);
  EXPECT_EQ(j["kind"], "polar");
  EXPECT_EQ(j["rows"], 5);
  const json& rows = j["table"]["rows"];
  // Symmetric section: Cl(-a) = -Cl(a), Cl(0) = 0, slope near 2 pi per radian (thickness adds a little).
  EXPECT_NEAR(rows[2][1].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(rows[0][1].get<double>(), -rows[4][1].get<double>(), 1e-5);  // (the paneling is not exactly symmetric)
  const double slope = (rows[3][1].get<double>() - rows[1][1].get<double>()) / (2 * std::numbers::pi / 180);
  EXPECT_GT(slope, 2 * std::numbers::pi);
  EXPECT_LT(slope, 1.15 * 2 * std::numbers::pi);

  r = solve(polar, "--table");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out), j["table"]);
  r = solve(polar, "--csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, contract::sweep_csv(j));
  // XFOIL-like: a comment block saying what was solved, then symbols with
  // units (ASCII), then the rows.
  EXPECT_THAT(r.out, StartsWith("# shearfoil " + std::string(contract::version()) + " polar\r\n"
                                "# airfoil: NACA 0012\r\n"
                                "# panels: 100 (50 upper, 50 lower), control point 0.6\r\n"
                                "# onset: uniform, speed 1\r\n"
                                "# viscous: none"));
  EXPECT_THAT(r.out, HasSubstr("\r\nalpha (deg),Cl,Cd,Cm_le,Cm_c/4,converged,iterations,status,message\r\n-2,"));
  const std::string data = r.out.substr(r.out.find("alpha (deg)"));
  const std::string plain = contract::table_to_csv(j["table"]);
  EXPECT_EQ(data.substr(data.find("\r\n")), plain.substr(plain.find("\r\n")));  // the same rows
  // Cl at 0 deg of the symmetric section is zero to round-off in the table
  // (|Cl| < 1e-12) and printed as 0, not as -1.4e-15.
  ASSERT_LT(std::abs(rows[2][1].get<double>()), 1e-12);
  EXPECT_THAT(r.out, HasSubstr("\r\n0,0,"));
  json tiny = {{"columns", {"a", "b", "c", "d"}}, {"rows", {{-1.3841e-15, 1e-12, -2.5e-13, 0.00012}}}};
  EXPECT_EQ(contract::table_to_csv(tiny), "a,b,c,d\r\n0,1e-12,0,0.00012\r\n");

  // The same range descending: the same angles in reverse order, each with
  // the coefficients the ascending sweep gave it.
  json down = polar;
  down["sweep"]["alpha_deg"] = {{"from", 2}, {"to", -2}, {"step", 1}};
  r = solve(down, "--table");
  ASSERT_EQ(r.code, 0) << r.err;
  json down_rows = json::parse(r.out)["rows"];
  ASSERT_EQ(down_rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& a = rows[rows.size() - 1 - i];
    EXPECT_EQ(down_rows[i][0], a[0]);
    for (int col = 1; col <= 4; ++col)
      EXPECT_DOUBLE_EQ(down_rows[i][col].get<double>(), a[col].get<double>()) << i << " " << col;
  }

  r = solve(minimal_case(), "--table");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_THAT(r.err, HasSubstr("need a sweep case"));
}

TEST_F(Cli, StationSolve) {
  json station = json::parse(R"({"airfoil": {"type": "joukowski"}, "domain": {"grid": 21},
    "onset": {"type": "wind_field", "units": {"length": "ft"}, "station": {"x": 1000, "altitude": 500}}})");
  auto r = solve(station);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["station"]["x"], 1000.0);
  // Past the axis the outflow is a tailwind flying +x: slower relative wind.
  EXPECT_GT(j["station"]["wind_u"].get<double>(), 0.0);
  EXPECT_LT(j["station"]["local_speed"].get<double>(), 1.0);
}

// `shearfoil windfield` prints a document that parse_windfield accepts, with
// the microburst's winds at the nodes, in the units asked for.
TEST_F(Cli, WindfieldDocumentReproducesTheMicroburst) {
  auto r = run("windfield --length ft --speed kt --nx 9 --nz 5 --x-min -2000 --x-max 2000 --z-min 0 --z-max 1000 "
               "--radius 3000 --max-outflow 20 --max-outflow-altitude 200 --outflow-depth 700 --x-center 100");
  ASSERT_EQ(r.code, 0) << r.err;
  auto p = contract::parse_windfield(json::parse(r.out));
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  const json& d = p.normalized;
  EXPECT_EQ(d["units"], json::parse(R"({"length": "ft", "speed": "kt"})"));
  EXPECT_EQ(d["nx"], 9);
  EXPECT_EQ(d["nz"], 5);
  EXPECT_EQ(d["dx"], 500.0);
  EXPECT_EQ(d["dz"], 250.0);
  const double ft = 0.3048, kt = 1852.0 / 3600.0;
  solver::microburst_targets t;
  t.radius = 3000 * ft;
  t.max_outflow = 20 * kt;
  t.max_outflow_altitude = 200 * ft;
  t.outflow_depth = 700 * ft;
  t.x_center = 100 * ft;
  const solver::microburst m = solver::make_microburst(t);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 9; ++i) {
      const solver::earth_wind w = m.at((-2000 + 500 * i) * ft, 250 * j * ft);
      const std::size_t k = static_cast<std::size_t>(j * 9 + i);
      EXPECT_NEAR(d["u"][k].get<double>(), w.u / kt, 1e-12 * (1 + std::abs(w.u / kt))) << i << "," << j;
      EXPECT_NEAR(d["w"][k].get<double>(), w.w / kt, 1e-12 * (1 + std::abs(w.w / kt))) << i << "," << j;
    }
  // Through the solver's grid (SI) the winds are the microburst's at the nodes.
  const solver::gridded_wind g = contract::gridded_wind_from_document(d);
  const solver::earth_wind at = g.at(g.x0 + 3 * g.dx, g.z0 + 2 * g.dz);
  const solver::earth_wind exact = m.at((-2000 + 1500) * ft, 500 * ft);
  EXPECT_NEAR(at.u, exact.u, 1e-12);
  EXPECT_NEAR(at.w, exact.w, 1e-12);

  // The CSV form is the same grid.
  auto c = run("windfield --csv --length ft --speed kt --nx 9 --nz 5 --x-min -2000 --x-max 2000 --z-min 0 "
               "--z-max 1000 --radius 3000 --max-outflow 20 --max-outflow-altitude 200 --outflow-depth 700 "
               "--x-center 100");
  ASSERT_EQ(c.code, 0) << c.err;
  auto q = contract::windfield_from_csv(c.out, "ft", "kt", d["name"].get<std::string>());
  ASSERT_TRUE(q.errors.empty()) << describe(q.errors);
  EXPECT_EQ(q.normalized, d);

  // --onset: a wind_field onset that a case accepts.
  auto o = run("windfield --onset --nx 3 --nz 3");
  ASSERT_EQ(o.code, 0) << o.err;
  json doc = {{"airfoil", {{"type", "joukowski"}}}, {"onset", json::parse(o.out)}};
  auto pc = contract::parse_case(doc);
  EXPECT_TRUE(pc.errors.empty()) << describe(pc.errors);
}

// `shearfoil windfield` defaults to m and m/s, the default of the API's
// wind-field documents and of a case's onset.units; its CSV states the units
// in a comment that the API honours, so the CSV needs no query to round-trip.
TEST_F(Cli, WindfieldDefaultsToTheApiUnitsAndItsCsvSaysSo) {
  auto r = run("windfield --nx 5 --nz 3");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["units"], (json{{"length", "m"}, {"speed", "m/s"}}));
  EXPECT_NEAR(d["x0"].get<double>(), -6000 * 0.3048, 1e-9);  // the sample corridor, in m
  auto c = run("windfield --csv --nx 5 --nz 3 --length ft --speed kt");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("# units: length ft, speed kt"), std::string::npos);
  auto q = contract::windfield_from_csv(c.out, "", "", "");
  ASSERT_TRUE(q.errors.empty()) << describe(q.errors);
  EXPECT_EQ(q.normalized["units"], (json{{"length", "ft"}, {"speed", "kt"}}));
  EXPECT_EQ(q.normalized["x0"], -6000.0);
  auto h = run("windfield --help");
  EXPECT_NE(h.out.find("(default m, as the API)"), std::string::npos) << h.out;
}

// A NACA 5-digit case from the command line is the solver's section of the
// same digits (the contract decodes "23012" into L, P, Q, TT).
TEST_F(Cli, Naca5CaseSolvesAsTheSolversSection) {
  json doc = json::parse(R"({"airfoil": {"type": "naca5", "code": "23012"}, "alpha_deg": 4,
                             "onset": {"type": "uniform", "speed": 1}})");
  auto r = solve(doc);
  ASSERT_EQ(r.code, 0) << r.err;
  json j = parse_result(r);
  solver::solve_case c;
  solver::naca5 n;
  c.shape = n;  // the defaults are 23012's digits: L 2, P 3, standard, 12 %
  c.alpha_deg = 4;
  const solver::solve_result direct = solver::solve(c);
  EXPECT_EQ(j["cl"].get<double>(), direct.cl);
  EXPECT_EQ(j["cm_c4"].get<double>(), direct.cm_c4);
  auto s = solve(doc, "--shape-dat");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_THAT(s.out, StartsWith("NACA 23012"));
  doc["airfoil"]["code"] = "23212";
  r = solve(doc);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("/airfoil/code: the third digit must be 0"));
}

// The CLI says the same in one line: the case's units and the pointer.
TEST_F(Cli, AStationBelowTheGroundIsOneLineInTheCaseUnits) {
  json doc = json::parse(R"({"airfoil": {"type": "joukowski"}, "onset": {"type": "wind_field",
    "units": {"length": "ft", "speed": "kt"}, "station": {"altitude": 100}}})");
  auto r = solve(doc);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "shearfoil: invalid case: /onset/station/altitude: the computational square reaches 150 ft "
                   "below the ground at altitude 100 ft (its lower edge is 250 ft below the station: domain.size "
                   "50 chords of 10 ft); fly higher or use a smaller domain.size\n");
}

TEST_F(Cli, WindfieldBadOptions) {
  for (const char* args : {"windfield --nx 1", "windfield --nx 600 --nz 600", "windfield --length km",
                           "windfield --speed mph", "windfield --radius -1", "windfield --x-min 5 --x-max 1",
                           "windfield --max-outflow-altitude 1000", "windfield --nx", "windfield --nx ten",
                           "windfield --frobnicate", "windfield --csv --onset"}) {
    auto r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_TRUE(one_line(r.err)) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  auto h = run("windfield --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_THAT(h.out, HasSubstr("Oseguera"));
}

// The shipped examples run in one command each, and the sample field files
// are what the script makes.
TEST_F(Cli, ShippedExamples) {
  const fs::path examples = fs::path(SHEARFOIL_SOURCE_DIR) / "examples";
  for (const char* name : {"naca0012-polar.json", "microburst-station.json", "microburst-crossing.json",
                           "microburst-crossing-alpha5.json", "sample-field-crossing.json"}) {
    auto r = run("solve " + quote((examples / name).string()));
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    json j = parse_result(r);
    EXPECT_EQ(j["status"], "ok") << name;
    if (j.contains("failed_rows")) {
      EXPECT_EQ(j["failed_rows"], 0) << name;
    }
    if (std::string(name) == "naca0012-polar.json") {
      EXPECT_EQ(j["rows"], 17);
    }
    if (std::string(name).find("crossing") == std::string::npos) continue;
    // Lift drops passing the centre at every altitude: the lowest Cl' on the
    // path against the first station's, 20-60 % at alpha 0 and 5 (the
    // dissertation's range) for the built-in microburst.
    const json& t = j["table"];
    ASSERT_EQ(t["columns"][7], "cl_prime");
    std::map<double, std::pair<double, double>> by_altitude;  // first, lowest
    for (const auto& row : t["rows"]) {
      const double a = row[0].get<double>(), cl = row[7].get<double>();
      auto it = by_altitude.find(a);
      if (it == by_altitude.end()) by_altitude[a] = {cl, cl};
      else it->second.second = std::min(it->second.second, cl);
    }
    EXPECT_EQ(by_altitude.size(), 4u) << name;
    for (const auto& [a, v] : by_altitude) {
      const double drop = 1 - v.second / v.first;
      EXPECT_GT(drop, 0.1) << name << " at " << a;
      EXPECT_LT(drop, 0.8) << name << " at " << a;
    }
  }
  // The sample files: the JSON and CSV forms are one grid, 49 x 17 in ft and kt.
  const std::string json_text = slurp(examples / "fields" / "microburst-sample.json");
  auto a = contract::parse_windfield(json::parse(json_text));
  ASSERT_TRUE(a.errors.empty()) << describe(a.errors);
  EXPECT_EQ(a.normalized["nx"], 49);
  EXPECT_EQ(a.normalized["nz"], 17);
  EXPECT_EQ(a.normalized["x0"], -6000.0);
  EXPECT_EQ(a.normalized["units"]["speed"], "kt");
  auto b = contract::windfield_from_csv(slurp(examples / "fields" / "microburst-sample.csv"), "ft", "kt",
                                      a.normalized["name"].get<std::string>());
  ASSERT_TRUE(b.errors.empty()) << describe(b.errors);
  EXPECT_EQ(b.normalized, a.normalized);
  auto regenerated = run("windfield --length ft --speed kt --nx 49 --nz 17 --x-min -6000 --x-max 6000 --z-min 0 "
                         "--z-max 2000 --name " + quote(a.normalized["name"].get<std::string>()));
  ASSERT_EQ(regenerated.code, 0);
  EXPECT_EQ(regenerated.out, json_text) << "examples/fields is stale: run scripts/make-sample-field.sh";
}

TEST_F(Cli, ViscousBadInputNamesTheFieldAndBoundaryLayerCsv) {
  const bad_case cases[] = {
      {"Re 0", R"({"viscous": {"reynolds": 0}})",
       "shearfoil: invalid case: /viscous/reynolds: must be > 0 and ≤ 1000000000"},
      {"ncrit 20", R"({"viscous": {"reynolds": 1e6, "ncrit": 20}})",
       "shearfoil: invalid case: /viscous/ncrit: must be between 1 and 15"},
      {"xtr 1.5", R"({"viscous": {"reynolds": 1e6, "xtr_upper": 1.5}})",
       "shearfoil: invalid case: /viscous/xtr_upper: must be between 0 and 1"},
  };
  for (const auto& c : cases) {
    json doc = minimal_case();
    doc.merge_patch(json::parse(c.patch));
    auto r = solve(doc);
    EXPECT_EQ(r.code, 2) << c.what;
    EXPECT_EQ(r.out, "") << c.what;
    EXPECT_EQ(r.err, std::string(c.expected) + "\n") << c.what;
  }
  json doc = minimal_case();
  doc["viscous"] = {{"reynolds", 1e6}};
  auto r = run("solve --bl-csv -", write("viscous.json", doc.dump()));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("surface,x,s,ue,dstar,theta,h,cf,n,state\nupper,", 0), 0u) << r.out.substr(0, 200);
  EXPECT_NE(r.out.find("\nlower,"), std::string::npos);
  r = run("solve --bl-csv -", write("inviscid.json", minimal_case().dump()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
}

}  // namespace
}  // namespace shearfoil::contract_test
