// `shearfoil windfield`: the built-in microburst (Oseguera & Bowles 1988)
// sampled onto a regular x, z grid, printed as the wind-field document that
// POST /v1/windfields takes (JSON), as its CSV form, or as a case's
// wind_field onset with the grid inline. Steps: read the options, resolve the
// units, check the grid, build the microburst, sample it, write it.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "shearfoil/solver/wind_field.hpp"

namespace shearfoil::cli {
namespace {

namespace solver = shearfoil::solver;

constexpr const char* usage =
    "usage: shearfoil windfield [options]\n"
    "\n"
    "Samples the built-in microburst (Oseguera & Bowles 1988, NASA TM-100632; its slice\n"
    "through the axis) onto a regular x, z grid and prints the wind-field document that\n"
    "POST /v1/windfields takes (JSON), or its CSV form.\n"
    "\n"
    "options (lengths in --length units, speeds in --speed units):\n"
    "  --length m|ft             length unit (default m, as the API)\n"
    "  --speed m/s|ft/s|kt       speed unit (default m/s, as the API)\n"
    "  --nx N, --nz N            nodes in x and z (default 49 and 17; nx*nz <= 250000)\n"
    "  --x-min X, --x-max X      x range (default -6000 ft to 6000 ft, given in --length)\n"
    "  --z-min Z, --z-max Z      altitude range (default 0 to 2000 ft, given in --length)\n"
    "  --radius R                downdraft radius (default 1000 m)\n"
    "  --max-outflow U           peak outflow (default 10 m/s)\n"
    "  --max-outflow-altitude Z  altitude of the peak outflow (default 60 m)\n"
    "  --outflow-depth Z         outflow depth z* (default 200 m)\n"
    "  --x-center X              axis position (default 0)\n"
    "  --name TEXT               the document's name\n"
    "  --csv                     print CSV (x,z,u,w, one line per node) instead of JSON\n"
    "  --onset                   print a case's wind_field onset with the grid inline\n"
    "  --pretty                  indent the JSON\n";

// The command line, in the units it names (lengths in `length`, speeds in `speed`).
struct options {
  std::string length = "m", speed = "m/s", name;  // the API's defaults
  bool csv = false, onset = false, pretty = false;
  double nx = 49, nz = 17;
  std::optional<double> x_min, x_max, z_min, z_max, radius, max_outflow, max_outflow_altitude, outflow_depth,
      x_center;
};

// The grid to print: nodes (x0 + i dx, z0 + j dz), winds at j*nx + i, all in
// the options' units.
struct sampled_grid {
  double x0 = 0, z0 = 0, dx = 0, dz = 0;
  int nx = 0, nz = 0;
  std::vector<double> u, w;
};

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

// Reads the options; an exit code when the command is done (0 after --help,
// 2 after a one-line error), nullopt to go on.
std::optional<int> read_options(const std::vector<std::string>& args, options& o) {
  struct numeric {
    const char* flag;
    std::optional<double>* value;
    double* plain;
  };
  const numeric numbers[] = {{"--nx", nullptr, &o.nx},
                             {"--nz", nullptr, &o.nz},
                             {"--x-min", &o.x_min, nullptr},
                             {"--x-max", &o.x_max, nullptr},
                             {"--z-min", &o.z_min, nullptr},
                             {"--z-max", &o.z_max, nullptr},
                             {"--radius", &o.radius, nullptr},
                             {"--max-outflow", &o.max_outflow, nullptr},
                             {"--max-outflow-altitude", &o.max_outflow_altitude, nullptr},
                             {"--outflow-depth", &o.outflow_depth, nullptr},
                             {"--x-center", &o.x_center, nullptr}};
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::fputs(usage, stdout);
      return 0;
    }
    if (a == "--csv") { o.csv = true; continue; }
    if (a == "--onset") { o.onset = true; continue; }
    if (a == "--pretty") { o.pretty = true; continue; }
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
      (a == "--length" ? o.length : a == "--speed" ? o.speed : o.name) = *v;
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
  if (o.csv && o.onset) {
    error_line("windfield: --csv and --onset exclude each other");
    return 2;
  }
  return std::nullopt;
}

// The metres per length unit and metres per second per speed unit of the
// options; false after a one-line error.
bool unit_factors(const options& o, double& lf, double& sf) {
  solver::length_unit lu;
  solver::speed_unit su;
  if (o.length == "m") lu = solver::length_unit::m;
  else if (o.length == "ft") lu = solver::length_unit::ft;
  else {
    error_line("windfield: --length must be m or ft, found '" + o.length + "'");
    return false;
  }
  if (o.speed == "m/s") su = solver::speed_unit::m_per_s;
  else if (o.speed == "ft/s") su = solver::speed_unit::ft_per_s;
  else if (o.speed == "kt") su = solver::speed_unit::knot;
  else {
    error_line("windfield: --speed must be m/s, ft/s or kt, found '" + o.speed + "'");
    return false;
  }
  lf = solver::to_metres(lu);
  sf = solver::to_metres_per_second(su);
  return true;
}

// The grid's nodes (winds not yet sampled); defaults are the sample corridor
// (-6000..6000 ft by 0..2000 ft) in the chosen unit. False after an error.
bool plan_grid(const options& o, double lf, sampled_grid& g) {
  if (o.nx != std::floor(o.nx) || o.nz != std::floor(o.nz) || o.nx < 2 || o.nz < 2 || o.nx > 100000 ||
      o.nz > 100000 || o.nx * o.nz > 250000) {
    error_line("windfield: --nx and --nz must be integers >= 2 (at most 100000 each) with nx*nz <= 250000");
    return false;
  }
  const double ft = solver::metres_per_foot / lf;
  const double x0 = o.x_min.value_or(-6000 * ft), x1 = o.x_max.value_or(6000 * ft);
  const double z0 = o.z_min.value_or(0.0), z1 = o.z_max.value_or(2000 * ft);
  if (!(x1 > x0) || !(z1 > z0)) {
    error_line("windfield: the ranges must have x-max > x-min and z-max > z-min");
    return false;
  }
  g.nx = static_cast<int>(o.nx);
  g.nz = static_cast<int>(o.nz);
  g.x0 = x0;
  g.z0 = z0;
  g.dx = (x1 - x0) / (g.nx - 1);
  g.dz = (z1 - z0) / (g.nz - 1);
  return true;
}

// The microburst's targets in SI (m, m/s): the options', or the solver's
// defaults (stated in SI) where not given.
solver::microburst_targets targets_of(const options& o, double lf, double sf) {
  const solver::microburst_targets d{};
  solver::microburst_targets t;
  t.radius = o.radius.value_or(d.radius / lf) * lf;
  t.max_outflow = o.max_outflow.value_or(d.max_outflow / sf) * sf;
  t.max_outflow_altitude = o.max_outflow_altitude.value_or(d.max_outflow_altitude / lf) * lf;
  t.outflow_depth = o.outflow_depth.value_or(d.outflow_depth / lf) * lf;
  t.x_center = o.x_center.value_or(d.x_center / lf) * lf;
  return t;
}

// "microburst (Oseguera-Bowles): radius 1000 m, ...", in the chosen units.
std::string default_name(const options& o, const solver::microburst_targets& t, double lf, double sf) {
  return "microburst (Oseguera-Bowles): radius " + number_text(t.radius / lf) + " " + o.length + ", max outflow " +
         number_text(t.max_outflow / sf) + " " + o.speed + " at " + number_text(t.max_outflow_altitude / lf) + " " +
         o.length + ", outflow depth " + number_text(t.outflow_depth / lf) + " " + o.length + ", centre x = " +
         number_text(t.x_center / lf) + " " + o.length;
}

// The winds at every node, in the chosen speed unit.
void sample(const solver::microburst& m, double lf, double sf, sampled_grid& g) {
  g.u.reserve(static_cast<std::size_t>(g.nx * g.nz));
  g.w.reserve(static_cast<std::size_t>(g.nx * g.nz));
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const solver::earth_wind v = m.at((g.x0 + i * g.dx) * lf, (g.z0 + j * g.dz) * lf);
      g.u.push_back(v.u / sf + 0.0);  // + 0.0: no "-0.0" on the axis
      g.w.push_back(v.w / sf + 0.0);
    }
}

void write_csv(const options& o, const std::string& name, const sampled_grid& g) {
  std::string out = "# " + name + "\n# units: length " + o.length + ", speed " + o.speed +
                    "; u along +x, w upward\nx,z,u,w\n";
  for (int j = 0; j < g.nz; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * g.nx + i);
      out += number_text(g.x0 + i * g.dx) + "," + number_text(g.z0 + j * g.dz) + "," + number_text(g.u[k]) + "," +
             number_text(g.w[k]) + "\n";
    }
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
}

// The document (or, with --onset, a case's wind_field onset), keys in reading
// order (name and units first), hence ordered_json.
void write_json(const options& o, const std::string& name, const sampled_grid& g) {
  using ordered = nlohmann::ordered_json;
  ordered units = {{"length", o.length}, {"speed", o.speed}};
  ordered doc = ordered::object();
  if (o.onset) {
    doc["type"] = "wind_field";
    doc["units"] = units;
    doc["field"] = ordered::object();
  } else {
    doc["name"] = name;
    doc["units"] = units;
  }
  ordered& grid = o.onset ? doc["field"] : doc;
  if (o.onset) grid["type"] = "grid";
  grid["x0"] = g.x0;
  grid["z0"] = g.z0;
  grid["dx"] = g.dx;
  grid["dz"] = g.dz;
  grid["nx"] = g.nx;
  grid["nz"] = g.nz;
  grid["u"] = g.u;
  grid["w"] = g.w;
  std::string out = o.pretty ? doc.dump(2) : doc.dump();
  out += '\n';
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
}

}  // namespace

int wind_field_command(const std::vector<std::string>& args) {
  options o;
  if (auto done = read_options(args, o)) return *done;
  double lf = 1, sf = 1;
  if (!unit_factors(o, lf, sf)) return 2;
  sampled_grid g;
  if (!plan_grid(o, lf, g)) return 2;
  const solver::microburst_targets t = targets_of(o, lf, sf);
  solver::microburst m;
  try {
    m = solver::make_microburst(t);
  } catch (const std::exception& e) {
    error_line(std::string("windfield: ") + e.what());
    return 2;
  }
  sample(m, lf, sf, g);
  const std::string name = o.name.empty() ? default_name(o, t, lf, sf) : o.name;
  if (o.csv) write_csv(o, name, g);
  else write_json(o, name, g);
  return 0;
}

}  // namespace shearfoil::cli
