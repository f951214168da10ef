// The `shearfoil` executable: one case on the command line (`solve`: a single
// solve, a station in a wind field, a polar or a flight, all through
// server::run_case), a wind-field document sampled from the built-in
// microburst (`windfield`), the embedded schemas (`schema`), and the HTTP
// service (`serve`, built from server/service/ when it is there).
//
// Exit codes of `solve`: 0 a result was printed (also when the iteration did
// not converge, or some rows of a sweep failed: see "converged", "status" and
// "failed_rows"); 2 the input was unusable (unreadable file, malformed JSON, a
// value outside the case schema, a stored wind field, which only the service
// can resolve), with exactly one line on stderr naming the field and the
// rule; 3 the solver failed on a valid case (bad_geometry, singular), with one
// line on stderr and the result JSON on stdout.
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "contract/assets.hpp"
#include "contract/case_json.hpp"
#include "contract/viscous_json.hpp"

#if defined(SHEARFOIL_HAVE_SERVICE) && __has_include("service/service.hpp")
#include "service/service.hpp"
#define SHEARFOIL_SERVE_AVAILABLE 1
#endif

namespace {

namespace server = shearfoil::server;
namespace solver = shearfoil::solver;
using json = nlohmann::json;

constexpr std::size_t max_input_bytes = 16u << 20;  // a case is at most ~400 kB of .dat text

constexpr const char* usage_text =
    "usage: shearfoil <command> [options]\n"
    "\n"
    "Aerodynamic coefficients of airfoils in wind shear (scalar/vector potential panel method).\n"
    "\n"
    "commands:\n"
    "  solve [--pretty] CASE.json   solve one case ('-' reads standard input) and print the\n"
    "                               result JSON on stdout (compact; indented with --pretty);\n"
    "                               a sweep's table alone with --table, as CSV with --csv;\n"
    "                               a viscous case's boundary layers as CSV with --bl-csv\n"
    "  windfield [options]          print a wind-field document sampled from the built-in\n"
    "                               microburst (see 'shearfoil windfield --help')\n"
    "  schema case|result           print the JSON Schema of a case or of a result\n"
    "  serve [options]              run the HTTP service (see 'shearfoil serve --help')\n"
    "  --version                    print the version\n"
    "  --help                       print this help\n"
    "\n"
    "exit codes of solve: 0 result printed (check \"converged\"), 2 bad input (one line on\n"
    "stderr naming the field and the rule), 3 solver failure (bad_geometry, singular; the\n"
    "result JSON is still printed).\n";

// One line on stderr, prefixed with the program name; control characters
// (a newline in a file name, say) are escaped so that it stays one line.
void error_line(std::string_view text) {
  std::string line = "shearfoil: ";
  for (char c : text) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      line += buf;
    } else {
      line += c;
    }
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), stderr);
}

// Reads a whole file (or stdin for "-"); on failure returns false and sets
// `error` to a one-line reason.
bool read_input(const std::string& path, std::string& text, std::string& error) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) {
    error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  char buf[65536];
  bool ok = true;
  while (true) {
    std::size_t n = std::fread(buf, 1, sizeof buf, f);
    text.append(buf, n);
    if (text.size() > max_input_bytes) {
      error = "cannot read " + path + ": larger than " + std::to_string(max_input_bytes >> 20) + " MiB";
      ok = false;
      break;
    }
    if (n < sizeof buf) {
      if (std::ferror(f)) {
        error = "cannot read " + path + ": " + std::strerror(errno);
        ok = false;
      }
      break;
    }
  }
  if (f != stdin) std::fclose(f);
  return ok;
}

void print_json(const json& j, bool pretty) {
  // Invalid UTF-8 cannot reach here (the parser rejects it), but never let a
  // dump throw halfway through the output: replace, do not abort.
  std::string out = pretty ? j.dump(2, ' ', false, json::error_handler_t::replace)
                           : j.dump(-1, ' ', false, json::error_handler_t::replace);
  out += '\n';
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
}

int cmd_solve(const std::vector<std::string>& args) {
  bool pretty = false, table = false, csv = false, bl_csv = false;
  std::vector<std::string> files;
  for (const auto& a : args) {
    if (a == "--pretty") pretty = true;
    else if (a == "--bl-csv") bl_csv = true;
    else if (a == "--compact") pretty = false;
    else if (a == "--table") table = true;
    else if (a == "--csv") table = csv = true;
    else if (a == "-h" || a == "--help") {
      std::cout << "usage: shearfoil solve [--pretty] [--table | --csv] CASE.json   ('-' reads standard input)\n"
                   "  --table  print only a sweep's table (JSON); --csv  the table as CSV\n"
                   "  --bl-csv the boundary layers of a viscous case as CSV (x, s, Ue, delta*, theta, H, Cf, N)\n";
      return 0;
    } else if (a.size() > 1 && a[0] == '-') {
      error_line("solve: unknown option '" + a + "' (usage: shearfoil solve [--pretty] CASE.json)");
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.size() != 1) {
    error_line("solve: expected one case file (usage: shearfoil solve [--pretty] CASE.json, '-' for stdin)");
    return 2;
  }
  const std::string& path = files.front();
  const std::string shown = path == "-" ? std::string("standard input") : path;

  std::string text, error;
  if (!read_input(path, text, error)) {
    error_line(error);
    return 2;
  }
  json document;
  try {
    document = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..."
    auto colon = what.find(": ", what.find("parse error"));
    std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
    error_line("malformed JSON in " + shown + " at byte " + std::to_string(e.byte) + ": " + reason);
    return 2;
  }

  server::parsed_case parsed = server::parse_case(document);
  if (!parsed.errors.empty()) {
    error_line("invalid case: " + server::summarize(parsed.errors));
    return 2;
  }
  const bool sweep = parsed.kind == server::case_kind::polar || parsed.kind == server::case_kind::flight;
  if (table && !sweep) {
    error_line("solve: --table and --csv need a sweep case (\"sweep\": polar or flight); this is a " +
               std::string(server::to_string(parsed.kind)) + " case");
    return 2;
  }

  if (bl_csv && (sweep || !parsed.normalized.contains("viscous"))) {
    error_line("solve: --bl-csv needs a single case with \"viscous\"");
    return 2;
  }

  const server::run_outcome outcome = server::run_case(parsed);
  auto print = [&] {
    if (bl_csv) {
      const std::string text = server::boundary_layer_csv(outcome.result);
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (csv) {
      const std::string text = server::table_to_csv(outcome.result.value("table", json::object()));
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fflush(stdout);
    } else if (table) {
      print_json(outcome.result.value("table", json::object()), pretty);
    } else {
      print_json(outcome.result, pretty);
    }
  };
  switch (outcome.status) {
    case solver::solve_status::ok:
    case solver::solve_status::not_converged:
    case solver::solve_status::canceled:
      print();
      return 0;
    case solver::solve_status::bad_input:
      // The contract let through a value the solver refuses: report it as bad
      // input, like any other.
      error_line("invalid case: " + outcome.message);
      return 2;
    case solver::solve_status::bad_geometry:
    case solver::solve_status::singular:
      break;
  }
  print();
  error_line(std::string("solver failed: ") + solver::to_string(outcome.status) +
             (outcome.message.empty() ? std::string() : ": " + outcome.message));
  return 3;
}

// ---------------------------------------------------------------- windfield

constexpr const char* windfield_usage =
    "usage: shearfoil windfield [options]\n"
    "\n"
    "Samples the built-in microburst (Oseguera & Bowles 1988, NASA TM-100632; its slice\n"
    "through the axis) onto a regular x, z grid and prints the wind-field document that\n"
    "POST /v1/windfields takes (JSON), or its CSV form.\n"
    "\n"
    "options (lengths in --length units, speeds in --speed units):\n"
    "  --length m|ft             length unit (default ft)\n"
    "  --speed m/s|ft/s|kt       speed unit (default kt)\n"
    "  --nx N, --nz N            nodes in x and z (default 49 and 17; nx*nz <= 250000)\n"
    "  --x-min X, --x-max X      x range (default -6000 ft to 6000 ft)\n"
    "  --z-min Z, --z-max Z      altitude range (default 0 to 2000 ft)\n"
    "  --radius R                downdraft radius (default 1000 m)\n"
    "  --max-outflow U           peak outflow (default 10 m/s)\n"
    "  --max-outflow-altitude Z  altitude of the peak outflow (default 60 m)\n"
    "  --outflow-depth Z         outflow depth z* (default 200 m)\n"
    "  --x-center X              axis position (default 0)\n"
    "  --name TEXT               the document's name\n"
    "  --csv                     print CSV (x,z,u,w, one line per node) instead of JSON\n"
    "  --onset                   print a case's wind_field onset with the grid inline\n"
    "  --pretty                  indent the JSON\n";

bool parse_number(const std::string& text, double& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  auto r = std::from_chars(first, last, out);
  return first != last && r.ec == std::errc() && r.ptr == last && std::isfinite(out);
}

// Shortest round-trip text of a number (for CSV).
std::string number_text(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

int cmd_windfield(const std::vector<std::string>& args) {
  std::string length = "ft", speed = "kt", name;
  bool csv = false, onset = false, pretty = false;
  double nx = 49, nz = 17;
  std::optional<double> x_min, x_max, z_min, z_max, radius, max_outflow, max_outflow_altitude, outflow_depth,
      x_center;
  struct numeric {
    const char* flag;
    std::optional<double>* value;
    double* plain;
  };
  const numeric numbers[] = {{"--nx", nullptr, &nx},
                             {"--nz", nullptr, &nz},
                             {"--x-min", &x_min, nullptr},
                             {"--x-max", &x_max, nullptr},
                             {"--z-min", &z_min, nullptr},
                             {"--z-max", &z_max, nullptr},
                             {"--radius", &radius, nullptr},
                             {"--max-outflow", &max_outflow, nullptr},
                             {"--max-outflow-altitude", &max_outflow_altitude, nullptr},
                             {"--outflow-depth", &outflow_depth, nullptr},
                             {"--x-center", &x_center, nullptr}};
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::fputs(windfield_usage, stdout);
      return 0;
    }
    if (a == "--csv") { csv = true; continue; }
    if (a == "--onset") { onset = true; continue; }
    if (a == "--pretty") { pretty = true; continue; }
    auto value = [&]() -> const std::string* {
      if (i + 1 >= args.size()) return nullptr;
      return &args[++i];
    };
    if (a == "--length" || a == "--speed" || a == "--name") {
      const std::string* v = value();
      if (!v) {
        error_line("windfield: " + a + " needs a value");
        return 2;
      }
      (a == "--length" ? length : a == "--speed" ? speed : name) = *v;
      continue;
    }
    const numeric* n = nullptr;
    for (const auto& candidate : numbers)
      if (a == candidate.flag) n = &candidate;
    if (!n) {
      error_line("windfield: unknown option '" + a + "' (try 'shearfoil windfield --help')");
      return 2;
    }
    const std::string* v = value();
    double d = 0.0;
    if (!v || !parse_number(*v, d)) {
      error_line("windfield: " + a + " needs a finite number" + (v ? ", found '" + *v + "'" : std::string()));
      return 2;
    }
    if (n->plain) *n->plain = d;
    else *n->value = d;
  }
  if (csv && onset) {
    error_line("windfield: --csv and --onset exclude each other");
    return 2;
  }
  solver::length_unit lu;
  solver::speed_unit su;
  if (length == "m") lu = solver::length_unit::m;
  else if (length == "ft") lu = solver::length_unit::ft;
  else {
    error_line("windfield: --length must be m or ft, found '" + length + "'");
    return 2;
  }
  if (speed == "m/s") su = solver::speed_unit::m_per_s;
  else if (speed == "ft/s") su = solver::speed_unit::ft_per_s;
  else if (speed == "kt") su = solver::speed_unit::knot;
  else {
    error_line("windfield: --speed must be m/s, ft/s or kt, found '" + speed + "'");
    return 2;
  }
  const double lf = solver::to_metres(lu), sf = solver::to_metres_per_second(su);
  if (nx != std::floor(nx) || nz != std::floor(nz) || nx < 2 || nz < 2 || nx > 100000 || nz > 100000 ||
      nx * nz > 250000) {
    error_line("windfield: --nx and --nz must be integers >= 2 (at most 100000 each) with nx*nz <= 250000");
    return 2;
  }
  // Defaults: the sample corridor (-6000..6000 ft by 0..2000 ft), the
  // solver's microburst targets (in m, m/s), converted to the chosen units.
  const double ft = solver::metres_per_foot / lf;
  const solver::microburst_targets d{};
  const double x0 = x_min.value_or(-6000 * ft), x1 = x_max.value_or(6000 * ft);
  const double z0 = z_min.value_or(0.0), z1 = z_max.value_or(2000 * ft);
  if (!(x1 > x0) || !(z1 > z0)) {
    error_line("windfield: the ranges must have x-max > x-min and z-max > z-min");
    return 2;
  }
  solver::microburst_targets t;
  t.radius = radius.value_or(d.radius / lf) * lf;
  t.max_outflow = max_outflow.value_or(d.max_outflow / sf) * sf;
  t.max_outflow_altitude = max_outflow_altitude.value_or(d.max_outflow_altitude / lf) * lf;
  t.outflow_depth = outflow_depth.value_or(d.outflow_depth / lf) * lf;
  t.x_center = x_center.value_or(d.x_center / lf) * lf;
  solver::microburst m;
  try {
    m = solver::make_microburst(t);
  } catch (const std::exception& e) {
    error_line(std::string("windfield: ") + e.what());
    return 2;
  }
  const int inx = static_cast<int>(nx), inz = static_cast<int>(nz);
  const double dx = (x1 - x0) / (inx - 1), dz = (z1 - z0) / (inz - 1);
  if (name.empty())
    name = "microburst (Oseguera-Bowles): radius " + number_text(t.radius / lf) + " " + length + ", max outflow " +
           number_text(t.max_outflow / sf) + " " + speed + " at " + number_text(t.max_outflow_altitude / lf) + " " +
           length + ", outflow depth " + number_text(t.outflow_depth / lf) + " " + length + ", centre x = " +
           number_text(t.x_center / lf) + " " + length;
  std::vector<double> u, w;
  u.reserve(static_cast<std::size_t>(inx * inz));
  w.reserve(static_cast<std::size_t>(inx * inz));
  for (int j = 0; j < inz; ++j)
    for (int i = 0; i < inx; ++i) {
      const solver::earth_wind v = m.at((x0 + i * dx) * lf, (z0 + j * dz) * lf);
      u.push_back(v.u / sf + 0.0);  // + 0.0: no "-0.0" on the axis
      w.push_back(v.w / sf + 0.0);
    }
  if (csv) {
    std::string out = "# " + name + "\n# units: length " + length + ", speed " + speed +
                      "; u along +x, w upward\nx,z,u,w\n";
    for (int j = 0; j < inz; ++j)
      for (int i = 0; i < inx; ++i) {
        const std::size_t k = static_cast<std::size_t>(j * inx + i);
        out += number_text(x0 + i * dx) + "," + number_text(z0 + j * dz) + "," + number_text(u[k]) + "," +
               number_text(w[k]) + "\n";
      }
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fflush(stdout);
    return 0;
  }
  // Keys in reading order (name and units first), hence ordered_json.
  using ordered = nlohmann::ordered_json;
  ordered units = {{"length", length}, {"speed", speed}};
  ordered doc = ordered::object();
  if (onset) {
    doc["type"] = "wind_field";
    doc["units"] = units;
    doc["field"] = ordered::object();
  } else {
    doc["name"] = name;
    doc["units"] = units;
  }
  ordered& grid = onset ? doc["field"] : doc;
  if (onset) grid["type"] = "grid";
  grid["x0"] = x0;
  grid["z0"] = z0;
  grid["dx"] = dx;
  grid["dz"] = dz;
  grid["nx"] = inx;
  grid["nz"] = inz;
  grid["u"] = u;
  grid["w"] = w;
  std::string out = pretty ? doc.dump(2) : doc.dump();
  out += '\n';
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  return 0;
}

int cmd_schema(const std::vector<std::string>& args) {
  if (args.size() != 1 || (args[0] != "case" && args[0] != "result")) {
    error_line("schema: expected 'case' or 'result' (usage: shearfoil schema case|result)");
    return 2;
  }
  auto text = server::find_asset("schema/" + args[0] + ".schema.json");
  if (!text) {
    error_line("schema: " + args[0] + " schema not embedded in this build");
    return 1;
  }
  std::fwrite(text->data(), 1, text->size(), stdout);
  if (text->empty() || text->back() != '\n') std::fputc('\n', stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(usage_text, stderr);
    return 2;
  }
  const std::string command = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);

  if (command == "--version" || command == "version") {
    std::cout << "shearfoil " << server::version() << "\n";
    return 0;
  }
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(usage_text, stdout);
    return 0;
  }
  try {
    if (command == "solve") return cmd_solve(args);
    if (command == "schema") return cmd_schema(args);
    if (command == "windfield") return cmd_windfield(args);
    if (command == "serve") {
#if defined(SHEARFOIL_SERVE_AVAILABLE)
      // The service takes the arguments that follow the word "serve".
      return shearfoil::server::run_service(argc - 2, argv + 2);
#else
      error_line("serve: not built");
      return 2;
#endif
    }
  } catch (const std::exception& e) {
    error_line(std::string("internal error: ") + e.what());
    return 1;
  }
  error_line("unknown command '" + command + "' (try 'shearfoil --help')");
  return 2;
}
