// Units of the service that need no server: configuration, Cp CSV and SVG,
// sweep plots, wind-field ids and documents, JSON log lines, Prometheus text,
// pagination cursors, the route table against schema/openapi.yaml.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "contract/assets.hpp"
#include "contract/run_case.hpp"
#include "service/config.hpp"
#include "service/cp_output.hpp"
#include "service/http_api.hpp"
#include "service/http_routes.hpp"
#include "service/logging.hpp"
#include "service/metrics.hpp"
#include "service/svg_plot.hpp"
#include "service/stored_wind_fields.hpp"
#include "xml_check.hpp"

namespace shearfoil::server {
namespace {

using nlohmann::json;

config_result parse(std::vector<const char*> args, std::map<std::string, std::string> env = {}) {
  return parse_config(static_cast<int>(args.size()), args.data(), [env](const char* name) -> const char* {
    auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  });
}

TEST(Config, DefaultsAreTheDocumentedOnes) {
  auto r = parse({});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->port, 8080);
  EXPECT_EQ(r.config->bind, "127.0.0.1");
  EXPECT_EQ(r.config->db_path, "./shearfoil.db");
  EXPECT_EQ(r.config->workers, 2);
  EXPECT_TRUE(r.config->api_token.empty());
}

TEST(Config, EnvironmentThenFlagsWhichWin) {
  auto r = parse({"--port", "9000", "--db=/tmp/x.db", "--api-token", "s3cret"},
                 {{"SHEARFOIL_PORT", "7000"}, {"SHEARFOIL_BIND", "0.0.0.0"}, {"SHEARFOIL_WORKERS", "1"},
                  {"SHEARFOIL_GRACE", "2.5"}, {"SHEARFOIL_MAX_BODY", "4096"}});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->port, 9000);
  EXPECT_EQ(r.config->bind, "0.0.0.0");
  EXPECT_EQ(r.config->db_path, "/tmp/x.db");
  EXPECT_EQ(r.config->workers, 1);
  EXPECT_DOUBLE_EQ(r.config->grace_seconds, 2.5);
  EXPECT_EQ(r.config->max_body, 4096u);
  EXPECT_EQ(r.config->api_token, "s3cret");
}

// One rule, the one --help and the README state: 1 or 2 workers (0, an
// API-only server, only on a PostgreSQL store where worker processes run).
TEST(Config, WorkersAreOneOrTwo) {
  for (const char* ok : {"1", "2"}) {
    auto r = parse({"--workers", ok});
    ASSERT_TRUE(r.config) << r.error;
    EXPECT_EQ(r.config->workers, std::stoi(ok));
    EXPECT_TRUE(r.warnings.empty());
  }
  for (const char* bad : {"3", "8", "1024"}) {
    auto r = parse({"--workers", bad});
    EXPECT_FALSE(r.config) << bad;
    EXPECT_EQ(r.error, std::string("--workers/SHEARFOIL_WORKERS: must be an integer 0..2, got '") + bad + "'");
  }
  auto zero = parse({"--workers", "0"});
  EXPECT_FALSE(zero.config);
  EXPECT_NE(zero.error.find("0 needs a postgresql:// --db"), std::string::npos) << zero.error;
  auto env = parse({}, {{"SHEARFOIL_WORKERS", "3"}});
  EXPECT_FALSE(env.config);
  EXPECT_NE(env.error.find("0..2"), std::string::npos) << env.error;
}

TEST(Config, BadValuesNameTheFlag) {
  for (auto args : std::vector<std::vector<const char*>>{
           {"--port", "70000"}, {"--port", "x"}, {"--workers", "0"}, {"--grace", "-1"},
           {"--max-body", "12"}, {"--bogus"}, {"--db"}, {"--http-threads", "1"}}) {
    auto r = parse(args);
    EXPECT_FALSE(r.config) << args[0];
    EXPECT_NE(r.error.find(args[0]), std::string::npos) << r.error;
  }
  EXPECT_TRUE(parse({"--help"}).help);
}

TEST(Config, PostgresUriPoolLeaseAndApiOnlyServers) {
  auto r = parse({"--db", "postgresql://u@db:5432/jobs", "--workers", "0", "--db-pool", "16", "--lease", "5"});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_EQ(r.config->workers, 0);
  EXPECT_EQ(r.config->db_pool, 16);
  EXPECT_DOUBLE_EQ(r.config->lease_seconds, 5.0);
  EXPECT_TRUE(r.config->http);
  for (auto args : std::vector<std::vector<const char*>>{{"--db-pool", "0"}, {"--lease", "0"}, {"--lease", "x"}}) {
    auto bad = parse(args);
    EXPECT_FALSE(bad.config) << args[0];
    EXPECT_NE(bad.error.find(args[0]), std::string::npos) << bad.error;
  }
}

TEST(Config, WorkerTakesAPostgresUriAndNoHttpFlags) {
  auto worker = [](std::vector<const char*> args, std::map<std::string, std::string> env = {}) {
    return parse_config(static_cast<int>(args.size()), args.data(),
                        [env](const char* name) -> const char* {
                          auto it = env.find(name);
                          return it == env.end() ? nullptr : it->second.c_str();
                        },
                        true);
  };
  auto r = worker({"--workers", "1"}, {{"SHEARFOIL_DB", "postgres://u@h/d"}, {"SHEARFOIL_PORT", "1"}});
  ASSERT_TRUE(r.config) << r.error;
  EXPECT_FALSE(r.config->http);
  EXPECT_EQ(r.config->workers, 1);
  EXPECT_EQ(r.config->db_path, "postgres://u@h/d");
  auto file = worker({"--db", "jobs.db"});
  EXPECT_FALSE(file.config);
  EXPECT_NE(file.error.find("postgresql://"), std::string::npos) << file.error;
  auto port = worker({"--db", "postgresql://u@h/d", "--port", "80"});
  EXPECT_FALSE(port.config);
  EXPECT_NE(port.error.find("--port"), std::string::npos) << port.error;
  EXPECT_FALSE(worker({"--db", "postgresql://u@h/d", "--workers", "0"}).config);
}

TEST(Config, PasswordsAreRedactedFromLocations) {
  EXPECT_EQ(redact_location("postgresql://u:secret@h:5432/d"), "postgresql://u:***@h:5432/d");
  EXPECT_EQ(redact_location("postgresql://u@h/d?password=secret&sslmode=require"),
            "postgresql://u@h/d?password=***&sslmode=require");
  EXPECT_EQ(redact_location("./shearfoil.db"), "./shearfoil.db");
  EXPECT_TRUE(is_postgres_location("postgres://h/d"));
  EXPECT_FALSE(is_postgres_location("postgresql.db"));
}

cp_distribution sample_cp() {
  // A cambered section's shape: suction peak near the upper leading edge.
  cp_distribution cp;
  for (int i = 0; i < 40; ++i) {
    double x = 0.5 * (1 - std::cos(M_PI * (i + 0.5) / 40));
    cp.upper.x.push_back(x);
    cp.upper.y.push_back(0.06 * std::sqrt(x) * (1 - x));
    cp.upper.cp.push_back(-1.8 * std::exp(-12 * x) - 0.3 * (1 - x));
    cp.lower.x.push_back(x);
    cp.lower.y.push_back(-0.04 * std::sqrt(x) * (1 - x));
    cp.lower.cp.push_back(0.9 * std::exp(-20 * x) + 0.05 * (1 - x));
  }
  return cp;
}

TEST(CpOutput, ReadsTheResultsSurfaceArrays) {
  json result = {{"surface",
                  {{"upper", {{"x", {0.1, 0.5}}, {"y", {0.05, 0.04}}, {"cp", {-1.0, -0.2}}}},
                   {"lower", {{"x", {0.1, 0.5}}, {"y", {-0.05, -0.04}}, {"cp", {0.3, 0.1}}}}}}};
  auto cp = cp_from_result(result);
  ASSERT_TRUE(cp);
  EXPECT_EQ(cp->upper.cp, (std::vector<double>{-1.0, -0.2}));
  EXPECT_EQ(cp_json(*cp)["lower"]["y"], json({-0.05, -0.04}));
  result["surface"]["upper"]["cp"] = {1.0};
  EXPECT_FALSE(cp_from_result(result));  // lengths disagree
  EXPECT_FALSE(cp_from_result(json::object()));
}

TEST(CpOutput, CsvHasAHeaderAndOneExactRowPerPoint) {
  auto cp = sample_cp();
  std::istringstream in(cp_csv(cp));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "surface,x,y,cp\r");
  int upper = 0, lower = 0;
  std::size_t i = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 4u) << line;
    const auto& curve = cells[0] == "upper" ? cp.upper : cp.lower;
    std::size_t k = cells[0] == "upper" ? i : i - cp.upper.x.size();
    EXPECT_EQ(std::stod(cells[1]), curve.x[k]);  // round-trip exact
    EXPECT_EQ(std::stod(cells[3]), curve.cp[k]);
    (cells[0] == "upper" ? upper : lower)++;
    ++i;
  }
  EXPECT_EQ(upper, 40);
  EXPECT_EQ(lower, 40);
}

TEST(CpOutput, SvgIsWellFormedWithAxesTicksLabelsAndMinusCpUp) {
  auto cp = sample_cp();
  const std::string svg = cp_svg(cp, "Job <1> & \"friends\"", "Cl = 0.5");
  auto doc = testing::parse_xml(svg);
  ASSERT_TRUE(doc.error.empty()) << doc.error;
  EXPECT_EQ(doc.elements[0].name, "svg");
  EXPECT_EQ(doc.elements[0].attributes["xmlns"], "http://www.w3.org/2000/svg");
  std::map<std::string, int> by_id;
  for (int k = 0; k < static_cast<int>(doc.elements.size()); ++k)
    if (doc.elements[k].attributes.count("id")) by_id[doc.elements[k].attributes["id"]] = k;
  for (const char* id : {"x-axis", "y-axis", "upper", "lower", "legend"}) EXPECT_TRUE(by_id.count(id)) << id;
  int x_labels = 0, y_labels = 0, polylines_upper = 0;
  bool has_xc = false, has_cp = false;
  std::vector<std::pair<double, double>> upper_points;
  for (auto& e : doc.elements) {
    if (e.name == "text" && e.parent == by_id["x-axis"]) ++x_labels;
    if (e.name == "text" && e.parent == by_id["y-axis"]) ++y_labels;
    if (e.name == "text" && e.text == "x/c") has_xc = true;
    if (e.name == "text" && e.text.find("Cp") != std::string::npos) has_cp = true;
    if (e.name == "polyline" && e.parent == by_id["upper"]) {
      ++polylines_upper;
      std::stringstream ss(e.attributes["points"]);
      std::string pair;
      while (ss >> pair) {
        auto comma = pair.find(',');
        upper_points.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
      }
    }
  }
  EXPECT_EQ(x_labels, 11);  // 0.0 .. 1.0
  EXPECT_GE(y_labels, 4);
  EXPECT_TRUE(has_xc);
  EXPECT_TRUE(has_cp);
  EXPECT_EQ(polylines_upper, 1);
  ASSERT_EQ(upper_points.size(), cp.upper.cp.size());
  // -Cp up: the suction peak (most negative Cp) is the highest point, i.e. the
  // smallest SVG y; x grows to the right.
  std::size_t peak = std::min_element(cp.upper.cp.begin(), cp.upper.cp.end()) - cp.upper.cp.begin();
  for (auto& p : upper_points) EXPECT_GE(p.second, upper_points[peak].second - 1e-9);
  EXPECT_LT(upper_points.front().first, upper_points.back().first);
  EXPECT_NE(svg.find("Job &lt;1&gt; &amp; &quot;friends&quot;"), std::string::npos);
}

TEST(CpOutput, SvgSurvivesEmptyAndNonFiniteInput) {
  cp_distribution cp;
  EXPECT_TRUE(testing::parse_xml(cp_svg(cp, "empty", "")).error.empty());
  cp = sample_cp();
  cp.upper.cp[3] = std::nan("");
  cp.lower.cp[5] = INFINITY;
  auto doc = testing::parse_xml(cp_svg(cp, "gaps", ""));
  EXPECT_TRUE(doc.error.empty()) << doc.error;
}

// A flight result as run_case writes it: two altitudes x 5 stations, the
// uniform comparison, one failed row (nulls) in the middle of the first.
json flight_result() {
  json rows = json::array();
  for (double alt : {250.0, 750.0})
    for (int i = 0; i < 5; ++i) {
      const double x = -2000.0 + 1000.0 * i;
      const bool failed = alt == 250.0 && i == 2;
      json cl = failed ? json(nullptr) : json(0.5 - 0.1 * std::cos(x / 2000.0) + alt * 1e-4);
      json cm = failed ? json(nullptr) : json(-0.12 + 0.01 * i);
      rows.push_back({alt, i, x, cl, cm, failed ? json(nullptr) : json(cl.get<double>() + 0.01),
                      failed ? json(nullptr) : json(cm.get<double>() - 0.002), failed ? "bad_geometry" : "ok"});
    }
  return {{"status", "ok"},
          {"kind", "flight"},
          {"case", {{"airfoil", {{"type", "naca4"}, {"code", "0012"}}}, {"alpha_deg", 5},
                    {"onset", {{"airspeed", 100}, {"units", {{"length", "ft"}, {"speed", "m/s"}}}}}}},
          {"table", {{"columns", {"altitude", "station", "x", "cl_prime", "cm_le_prime", "cl_prime_uniform",
                                  "cm_le_prime_uniform", "status"}},
                     {"units", {{"altitude", "ft"}, {"x", "ft"}}},
                     {"rows", rows}}}};
}

// The <g class="series..."> groups of each panel: (class, data-label, polylines).
struct series_info {
  std::string cls, label;
  int polylines = 0;
};
std::vector<std::vector<series_info>> panels_of(const testing::xml_document& doc) {
  std::vector<std::vector<series_info>> out;
  std::map<int, std::size_t> panel_index;
  std::map<int, std::pair<std::size_t, std::size_t>> series_index;
  for (int k = 0; k < static_cast<int>(doc.elements.size()); ++k) {
    const auto& e = doc.elements[k];
    auto cls = e.attributes.count("class") ? e.attributes.at("class") : std::string();
    if (cls == "panel") {
      panel_index[k] = out.size();
      out.emplace_back();
    } else if (cls.starts_with("series") && panel_index.count(e.parent)) {
      auto& list = out[panel_index[e.parent]];
      series_index[k] = {panel_index[e.parent], list.size()};
      list.push_back({cls, e.attributes.count("data-label") ? e.attributes.at("data-label") : ""});
    } else if (e.name == "polyline" && series_index.count(e.parent)) {
      auto [p, i] = series_index[e.parent];
      ++out[p][i].polylines;
    }
  }
  return out;
}

TEST(SweepPlot, AFlightHasTwoPanelsOneCurvePerAltitudeAndNullsBreakTheLine) {
  auto figure = sweep_figure(flight_result(), "job 7");
  ASSERT_TRUE(figure);
  const std::string svg = render_plot_svg(*figure);
  auto doc = testing::parse_xml(svg);
  ASSERT_TRUE(doc.error.empty()) << doc.error;
  auto panels = panels_of(doc);
  ASSERT_EQ(panels.size(), 2u);
  for (auto& p : panels) {
    ASSERT_EQ(p.size(), 4u);  // 2 altitudes x (solid, dashed)
    EXPECT_EQ(p[0].cls, "series");
    EXPECT_EQ(p[0].label, "250 ft");
    EXPECT_EQ(p[0].polylines, 2);  // the failed station splits it
    EXPECT_EQ(p[1].cls, "series dashed");
    EXPECT_EQ(p[1].polylines, 2);
    EXPECT_EQ(p[2].label, "750 ft");
    EXPECT_EQ(p[2].polylines, 1);
    EXPECT_EQ(p[3].polylines, 1);
  }
  for (const char* text : {"Cl\xE2\x80\xB2", "Cm,le\xE2\x80\xB2", "x (ft)", "altitude 250 ft", "altitude 750 ft",
                           "uniform centre wind", "job 7", "-2000", "2000"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(SweepPlot, APolarAndOddInputStayValidXml) {
  json polar = {{"kind", "polar"},
                {"status", "ok"},
                {"case", {{"airfoil", {{"type", "coordinates"}, {"name", "<my> & \"foil\""}}}}},
                {"table", {{"columns", {"alpha_deg", "cl", "cd", "cm_le"}},
                           {"rows", {{-2, -0.1, 0, 0.01}, {0, 0.1, 0, -0.05}, {2, 0.3, 0, -0.1}}}}}};
  auto figure = sweep_figure(polar, "job <1>");
  ASSERT_TRUE(figure);
  const std::string svg = render_plot_svg(*figure);
  auto doc = testing::parse_xml(svg);
  ASSERT_TRUE(doc.error.empty()) << doc.error;
  EXPECT_NE(svg.find("&lt;my&gt; &amp; &quot;foil&quot;"), std::string::npos);
  EXPECT_NE(svg.find("job &lt;1&gt;"), std::string::npos);
  auto panels = panels_of(doc);
  ASSERT_EQ(panels.size(), 2u);
  EXPECT_EQ(panels[0].size(), 1u);
  EXPECT_EQ(panels[0][0].polylines, 1);

  // One point, all nulls, a constant curve: still a document.
  polar["table"]["rows"] = {{0, 0.2, 0, -0.05}};
  EXPECT_TRUE(testing::parse_xml(render_plot_svg(*sweep_figure(polar, "one"))).error.empty());
  polar["table"]["rows"] = {{0, nullptr, nullptr, nullptr}, {1, nullptr, nullptr, nullptr}};
  EXPECT_TRUE(testing::parse_xml(render_plot_svg(*sweep_figure(polar, "nulls"))).error.empty());
  polar["table"]["rows"] = {{0, 1, 0, 1}, {1, 1, 0, 1}};
  EXPECT_TRUE(testing::parse_xml(render_plot_svg(*sweep_figure(polar, "flat"))).error.empty());
  EXPECT_TRUE(testing::parse_xml(render_plot_svg(plot_figure{})).error.empty());

  std::string why;
  EXPECT_FALSE(sweep_figure(json{{"kind", "single"}, {"cl", 1}}, "x", &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(sweep_figure(json{{"kind", "flight"}, {"table", {{"columns", {"x"}}, {"rows", json::array()}}}}, "x"));
}

TEST(WindFieldIds, RoundTripAndRejectEverythingElse) {
  EXPECT_EQ(wind_field_id_text(7), "wf_7");
  EXPECT_EQ(parse_wind_field_id("wf_7"), 7);
  EXPECT_EQ(parse_wind_field_id("wf_123456789"), 123456789);
  for (const char* bad : {"", "7", "wf_", "wf_0", "wf_07", "wf_-1", "wf_1x", "WF_1", "wf_99999999999999999999"})
    EXPECT_FALSE(parse_wind_field_id(bad)) << bad;
}

TEST(WindFieldDocuments, GetAddsIdCreatedAtAndLinksToTheStoredText) {
  windfield_record r;
  r.meta.id = 3;
  r.meta.created_ms = 1700000000000;
  r.document_json = R"({"dx":1.0,"u":[1,2]})";
  auto doc = json::parse(wind_field_document_text(r));
  EXPECT_EQ(doc["id"], "wf_3");
  EXPECT_EQ(doc["links"]["self"], "/v1/windfields/wf_3");
  EXPECT_TRUE(doc["created_at"].is_string());
  EXPECT_EQ(doc["u"], json({1, 2}));
  r.document_json = "{}";
  EXPECT_EQ(json::parse(wind_field_document_text(r))["id"], "wf_3");
  auto meta = wind_field_meta_of(json{{"name", "n"}, {"units", {{"length", "ft"}, {"speed", "kt"}}}, {"x0", -1},
                                     {"z0", 0}, {"dx", 0.5}, {"dz", 2}, {"nx", 5}, {"nz", 3}});
  ASSERT_TRUE(meta);
  meta->id = 1;
  auto j = wind_field_meta_json(*meta);
  EXPECT_DOUBLE_EQ(j["x_max"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["z_max"].get<double>(), 4.0);
  EXPECT_EQ(j["nodes"], 15);
  EXPECT_EQ(j["units"]["speed"], "kt");
  EXPECT_FALSE(wind_field_meta_of(json{{"nx", 2}}));
}

TEST(Logging, EveryLineIsOneJsonObjectWithTheMessageEscaped) {
  const std::string nasty = "quote \" backslash \\ newline \n tab \t bell \x07 end";
  auto line = format_log_line("2026-01-01T00:00:00.000Z", "warning", nasty);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  auto j = json::parse(line);
  EXPECT_EQ(j["msg"], nasty);
  EXPECT_EQ(j["level"], "warning");
  // Structured fields are spliced in next to the message.
  auto spliced = format_log_line("t", "info", "\x1ehttp request\x1e{\"status\":404,\"path\":\"/a\\\"b\"}");
  auto k = json::parse(spliced);
  EXPECT_EQ(k["msg"], "http request");
  EXPECT_EQ(k["status"], 404);
  EXPECT_EQ(k["path"], "/a\"b");
  // Something that only looks like a field block is escaped, not spliced.
  auto fake = json::parse(format_log_line("t", "info", "\x1ex\x1enot json"));
  EXPECT_TRUE(fake["msg"].is_string());
}

TEST(Metrics, PrometheusTextHasTypesCountersAndCumulativeBuckets) {
  metrics m;
  m.observe_http("/v1/jobs", "POST", 202, 0.002);
  m.observe_http("/v1/jobs", "POST", 202, 0.004);
  m.observe_http("/v1/jobs/{id}", "GET", 404, 0.0001);
  m.observe_solve("succeeded", 0.0012);
  m.observe_solve("failed", 3.0);
  auto text = m.render({{job_status::queued, 7}, {job_status::succeeded, 3}});
  EXPECT_NE(text.find("# TYPE shearfoil_http_requests_total counter"), std::string::npos);
  EXPECT_NE(text.find("shearfoil_http_requests_total{route=\"/v1/jobs\",method=\"POST\",code=\"202\"} 2"),
            std::string::npos);
  EXPECT_NE(text.find("shearfoil_jobs{status=\"queued\"} 7"), std::string::npos);
  EXPECT_NE(text.find("shearfoil_queue_depth 7"), std::string::npos);
  EXPECT_NE(text.find("shearfoil_solve_seconds_bucket{le=\"0.0025\"} 1"), std::string::npos);
  EXPECT_NE(text.find("shearfoil_solve_seconds_bucket{le=\"+Inf\"} 2"), std::string::npos);
  EXPECT_NE(text.find("shearfoil_solve_seconds_count 2"), std::string::npos);
  // Every non-comment line is "name{labels} value" with a numeric value.
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    auto space = line.rfind(' ');
    ASSERT_NE(space, std::string::npos) << line;
    EXPECT_NO_THROW((void)std::stod(line.substr(space + 1))) << line;
  }
}

TEST(Cursor, RoundTripsAndRejectsAnythingElse) {
  for (std::int64_t id : {1LL, 42LL, 99999LL, 9007199254740993LL}) {
    auto c = encode_cursor(id);
    EXPECT_EQ(c.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"),
              std::string::npos);
    EXPECT_EQ(decode_cursor(c), id);
  }
  for (const std::string& bad : std::vector<std::string>{"", "abc", "!!!!", "42", std::string(100, 'A'), encode_cursor(5) + "=="})
    EXPECT_FALSE(decode_cursor(bad)) << bad;
}

TEST(RouteLabel, UsesTemplatesNotRawPaths) {
  EXPECT_EQ(route_label("/v1/jobs/123"), "/v1/jobs/{id}");
  EXPECT_EQ(route_label("/v1/jobs/123/cp.svg"), "/v1/jobs/{id}/cp.svg");
  EXPECT_EQ(route_label("/v1/jobs:batch"), "/v1/jobs:batch");
  EXPECT_EQ(route_label("/v1/jobs/9/table"), "/v1/jobs/{id}/table");
  EXPECT_EQ(route_label("/v1/jobs/9/plot.svg"), "/v1/jobs/{id}/plot.svg");
  EXPECT_EQ(route_label("/v1/windfields"), "/v1/windfields");
  EXPECT_EQ(route_label("/v1/windfields/wf_3"), "/v1/windfields/{id}");
  EXPECT_EQ(route_label("/v1/windfields/wf_3/u"), "unmatched");
  EXPECT_EQ(route_label("/no/such/thing"), "unmatched");
}

// The OpenAPI description (as embedded in the executable) documents exactly
// the routes the server answers, with the same methods: every path under
// "paths:" with its operations (get, post, delete, ...), against the route
// table. HEAD and OPTIONS are implied by the server and not documented.
TEST(RouteTable, EqualsTheOpenApiPaths) {
  auto yaml = contract::find_asset("schema/openapi.yaml");
  ASSERT_TRUE(yaml);
  std::map<std::string, std::set<std::string>> documented;
  std::istringstream in{std::string(*yaml)};
  const std::regex path_line(R"(^  (/\S*):\s*$)"), method_line(R"(^    (get|put|post|delete|patch|head|options):\s*$)");
  bool in_paths = false;
  std::string current, line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ' && line[0] != '#') in_paths = line.starts_with("paths:");
    if (!in_paths) continue;
    std::smatch m;
    if (std::regex_match(line, m, path_line)) {
      current = m[1];
      documented[current];
    } else if (!current.empty() && std::regex_match(line, m, method_line)) {
      std::string method = m[1];
      for (auto& ch : method) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      documented[current].insert(method);
    }
  }
  std::map<std::string, std::set<std::string>> routed;
  for (const route& r : route_table())
    for (const auto& method : r.methods) routed[std::string(r.path)].insert(std::string(method.method));
  EXPECT_GE(routed.size(), 18u);
  EXPECT_EQ(documented, routed);
}

TEST(RouteTable, AllowHeaderListsHeadAfterGet) {
  for (const route& r : route_table()) {
    const std::string allow = allowed_methods(r);
    EXPECT_EQ(allow.find("GET") != std::string::npos, allow.find("GET, HEAD") != std::string::npos) << r.path;
  }
  EXPECT_EQ(route_label("/"), "/");
  EXPECT_EQ(route_label("/index.html"), "/{asset}");
}

}  // namespace
}  // namespace shearfoil::server
