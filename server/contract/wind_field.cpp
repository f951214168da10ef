// Wind-field documents: the JSON body of POST /v1/windfields (and the grid of
// a case's inline wind_field), and the CSV upload that becomes the same
// document. Everything here checks user input and names the failing field (a
// JSON pointer) or CSV line; nothing throws for bad input, and every size is
// checked before anything is allocated from it.
//
// The CSV grid is inferred: the distinct x values and the distinct z values
// must each be equally spaced (within 1e-6 of the spacing), and every (x, z)
// pair of that grid must appear exactly once, in any order. Nodes are
// matched by sorting their grid indices, so a missing node and a duplicate
// are both found in O(n log n) without a table of nx * nz entries (a file
// with 250000 distinct x values would otherwise ask for 6e10).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "contract/wind_field.hpp"

#include "contract/detail.hpp"

namespace shearfoil::contract {
namespace {

using json = nlohmann::json;

// Shortest round-trip text of a number, for messages.
std::string num(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : std::string("?");
}



// A JSON number that is not a boolean (nlohmann keeps them apart already) and finite.
bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// nx / nz: an integer, or a float with an integral value (JSON Schema counts 49.0 as 49).
bool integer_value(const json& v, long long& out) {
  if (v.is_number_integer()) {
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) return false;
    out = v.get<long long>();
    return true;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9e15) return false;
    out = static_cast<long long>(d);
    return true;
  }
  return false;
}

const char* length_names = "m or ft";
const char* speed_names = "m/s, ft/s or kt";

}  // namespace

namespace detail {

// A user-supplied string made safe for a one-line message: control characters
// escaped, cut to `limit` bytes at a UTF-8 boundary.
std::string printable(std::string_view s, std::size_t limit) {
  bool cut = false;
  if (s.size() > limit) {
    std::size_t n = limit;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    s = s.substr(0, n);
    cut = true;
  }
  std::string out;
  for (char c : s) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  if (cut) out += "…";
  return out;
}

std::string escape_token(std::string_view t) {
  std::string out;
  for (char c : t) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

bool length_unit_of(std::string_view name, solver::length_unit& out) {
  if (name == "m") out = solver::length_unit::m;
  else if (name == "ft") out = solver::length_unit::ft;
  else return false;
  return true;
}

bool speed_unit_of(std::string_view name, solver::speed_unit& out) {
  if (name == "m/s") out = solver::speed_unit::m_per_s;
  else if (name == "ft/s") out = solver::speed_unit::ft_per_s;
  else if (name == "kt") out = solver::speed_unit::knot;
  else return false;
  return true;
}

void check_grid_members(const json& g, const std::string& prefix, std::vector<field_error>& out) {
  auto at = [&](const char* key) { return prefix + "/" + key; };
  bool ok = true;
  for (const char* key : {"x0", "z0"}) {
    auto it = g.find(key);
    if (it == g.end()) {
      out.push_back({at(key), "is required"});
      ok = false;
    } else if (!finite_number(*it) || std::abs(it->get<double>()) > max_field_position) {
      out.push_back({at(key), "must be a number between -10000000 and 10000000"});
      ok = false;
    }
  }
  for (const char* key : {"dx", "dz"}) {
    auto it = g.find(key);
    if (it == g.end()) {
      out.push_back({at(key), "is required"});
      ok = false;
    } else if (!finite_number(*it) || !(it->get<double>() > 0.0) || it->get<double>() > max_field_position) {
      out.push_back({at(key), "must be a number > 0 and ≤ 10000000"});
      ok = false;
    }
  }
  long long n[2] = {0, 0};
  const char* count_keys[2] = {"nx", "nz"};
  for (int k = 0; k < 2; ++k) {
    auto it = g.find(count_keys[k]);
    if (it == g.end()) {
      out.push_back({at(count_keys[k]), "is required"});
      ok = false;
    } else if (!integer_value(*it, n[k]) || n[k] < 2 || n[k] > max_field_side) {
      out.push_back({at(count_keys[k]), "must be an integer between 2 and 100000"});
      ok = false;
      n[k] = 0;
    }
  }
  const bool counts_ok = n[0] >= 2 && n[1] >= 2;
  const auto total = static_cast<std::uint64_t>(n[0]) * static_cast<std::uint64_t>(n[1]);
  if (counts_ok && total > max_field_nodes) {
    out.push_back({at("nx"), "nx*nz must be at most 250000 (is " + std::to_string(total) + ")"});
    ok = false;
  }
  for (const char* key : {"u", "w"}) {
    auto it = g.find(key);
    if (it == g.end()) {
      out.push_back({at(key), "is required"});
      continue;
    }
    if (!it->is_array()) {
      out.push_back({at(key), "must be an array of numbers (nx*nz values, x fastest)"});
      continue;
    }
    if (counts_ok && total <= max_field_nodes && it->size() != total) {
      out.push_back({at(key), "expected " + std::to_string(total) + " values (nx*nz), found " +
                                  std::to_string(it->size())});
      continue;
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& v = (*it)[i];
      if (!finite_number(v) || std::abs(v.get<double>()) > max_field_wind) {
        out.push_back({at(key) + "/" + std::to_string(i), "must be a finite number between -10000 and 10000"});
        break;  // one per array: a bad export would otherwise give 250000 lines
      }
    }
  }
  if (!ok) return;
  // The far corner must stay representable and reasonable.
  for (int k = 0; k < 2; ++k) {
    const double origin = g.at(k == 0 ? "x0" : "z0").get<double>();
    const double step = g.at(k == 0 ? "dx" : "dz").get<double>();
    const double far = origin + static_cast<double>(n[k] - 1) * step;
    if (!(std::abs(far) <= max_field_extent))
      out.push_back({at(k == 0 ? "dx" : "dz"), std::string("the grid must end within 1e8 of the origin; ") +
                                                   (k == 0 ? "x0 + (nx-1)*dx" : "z0 + (nz-1)*dz") + " = " +
                                                   num(far)});
  }
}

solver::gridded_wind grid_of(const json& g) {
  solver::gridded_wind f;
  f.x0 = g.at("x0").get<double>();
  f.z0 = g.at("z0").get<double>();
  f.dx = g.at("dx").get<double>();
  f.dz = g.at("dz").get<double>();
  long long nx = 0, nz = 0;
  integer_value(g.at("nx"), nx);
  integer_value(g.at("nz"), nz);
  f.nx = static_cast<int>(nx);
  f.nz = static_cast<int>(nz);
  const json& u = g.at("u");
  const json& w = g.at("w");
  f.u.reserve(u.size());
  f.w.reserve(w.size());
  for (const auto& v : u) f.u.push_back(v.get<double>());
  for (const auto& v : w) f.w.push_back(v.get<double>());
  return f;
}

}  // namespace detail

namespace {

// The document from its parts (the normalized form both routes produce).
json document_of(const std::string& name, const std::string& length, const std::string& speed, double x0, double z0,
                 double dx, double dz, long long nx, long long nz, json u, json w) {
  json d;
  d["name"] = name;
  d["units"] = {{"length", length}, {"speed", speed}};
  d["x0"] = x0;
  d["z0"] = z0;
  d["dx"] = dx;
  d["dz"] = dz;
  d["nx"] = nx;
  d["nz"] = nz;
  d["u"] = std::move(u);
  d["w"] = std::move(w);
  return d;
}

void check_name(const std::string& name, const std::string& pointer, std::vector<field_error>& out) {
  if (name.size() > 200) out.push_back({pointer, "must be at most 200 characters"});
}

}  // namespace

parsed_windfield parse_windfield(const json& body) {
  parsed_windfield r;
  if (!body.is_object()) {
    r.errors.push_back({"", "must be an object: a wind-field document {name, units, x0, z0, dx, dz, nx, nz, u, w}"});
    return r;
  }
  static const char* known[] = {"name", "units", "x0", "z0", "dx", "dz", "nx", "nz", "u", "w"};
  static const char* metadata[] = {"id", "created_at", "links", "x_max", "z_max"};  // what GET adds
  for (auto it = body.begin(); it != body.end(); ++it) {
    auto is = [&](const char* k) { return it.key() == k; };
    if (std::any_of(std::begin(known), std::end(known), is) ||
        std::any_of(std::begin(metadata), std::end(metadata), is))
      continue;
    r.errors.push_back({"/" + detail::escape_token(it.key()), "unknown property '" + detail::printable(it.key()) + "'"});
  }
  std::string name;
  if (auto it = body.find("name"); it != body.end()) {
    if (!it->is_string()) r.errors.push_back({"/name", "must be a string"});
    else {
      name = it->get<std::string>();
      check_name(name, "/name", r.errors);
    }
  }
  std::string length = "m", speed = "m/s";
  if (auto it = body.find("units"); it != body.end()) {
    if (!it->is_object()) {
      r.errors.push_back({"/units", "must be an object {\"length\": \"m\"|\"ft\", \"speed\": \"m/s\"|\"ft/s\"|\"kt\"}"});
    } else {
      for (auto u = it->begin(); u != it->end(); ++u)
        if (u.key() != "length" && u.key() != "speed")
          r.errors.push_back({"/units/" + detail::escape_token(u.key()), "unknown property '" + detail::printable(u.key()) + "'"});
      solver::length_unit lu;
      solver::speed_unit su;
      if (auto l = it->find("length"); l != it->end()) {
        if (!l->is_string() || !detail::length_unit_of(l->get<std::string>(), lu))
          r.errors.push_back({"/units/length", std::string("must be one of ") + length_names});
        else length = l->get<std::string>();
      }
      if (auto s = it->find("speed"); s != it->end()) {
        if (!s->is_string() || !detail::speed_unit_of(s->get<std::string>(), su))
          r.errors.push_back({"/units/speed", std::string("must be one of ") + speed_names});
        else speed = s->get<std::string>();
      }
    }
  }
  detail::check_grid_members(body, "", r.errors);
  if (!r.errors.empty()) return r;

  long long nx = 0, nz = 0;
  const solver::gridded_wind g = detail::grid_of(body);
  nx = g.nx;
  nz = g.nz;
  r.normalized = document_of(name, length, speed, g.x0, g.z0, g.dx, g.dz, nx, nz, json(g.u), json(g.w));
  return r;
}

solver::gridded_wind gridded_wind_from_document(const json& normalized) {
  solver::gridded_wind g = detail::grid_of(normalized);
  solver::length_unit lu = solver::length_unit::m;
  solver::speed_unit su = solver::speed_unit::m_per_s;
  if (auto u = normalized.find("units"); u != normalized.end() && u->is_object()) {
    detail::length_unit_of(u->value("length", "m"), lu);
    detail::speed_unit_of(u->value("speed", "m/s"), su);
  }
  g.convert_to_si(lu, su);
  return g;
}

// ---------------------------------------------------------------- CSV

namespace {

std::string_view trim(std::string_view t) {
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (!t.empty() && space(t.front())) t.remove_prefix(1);
  while (!t.empty() && space(t.back())) t.remove_suffix(1);
  return t;
}

// One CSV field: trimmed, surrounding double quotes removed (a spreadsheet's
// "x"; the values we need never contain commas or quotes).
std::string_view unquote(std::string_view t) {
  t = trim(t);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = trim(t.substr(1, t.size() - 2));
  return t;
}

void split_fields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(unquote(line.substr(start)));
      return;
    }
    out.push_back(unquote(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

bool parse_double(std::string_view t, double& v) {
  if (t.size() > 1 && t[0] == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

struct csv_node {
  double x, z, u, w;
  int line;
};

// The distinct values of one coordinate, checked for regular spacing. On
// failure returns the offending value in `bad` and a reason.
struct axis {
  double origin = 0.0, step = 0.0;
  long long count = 0;
};

std::string regular_axis(std::vector<double> values, const char* name, axis& a, double& bad) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  a.count = static_cast<long long>(values.size());
  if (values.size() < 2)
    return std::string("needs at least 2 distinct ") + name + " values (found " + std::to_string(values.size()) +
           (values.size() == 1 ? ": " + num(values[0]) : std::string()) + ")";
  a.origin = values.front();
  a.step = (values.back() - values.front()) / static_cast<double>(values.size() - 1);
  for (std::size_t i = 1; i + 1 < values.size(); ++i) {
    const double expected = a.origin + static_cast<double>(i) * a.step;
    if (std::abs(values[i] - expected) > 1e-6 * a.step) {
      bad = values[i];
      return std::string(name) + " = " + num(values[i]) + " breaks the regular spacing: the " +
             std::to_string(values.size()) + " distinct " + name + " values from " + num(values.front()) + " to " +
             num(values.back()) + " need a spacing of " + num(a.step) + " (value " + std::to_string(i + 1) +
             " should be " + num(expected) + ")";
    }
  }
  return {};
}

}  // namespace

namespace {

// The units a CSV states in a comment line "# units: length ft, speed kt"
// (what `shearfoil windfield --csv` writes; case-insensitive, text after a
// ';' ignored). Empty names when the file has no such line.
struct csv_units_comment {
  std::string length, speed;
  int line = 0;       // the comment's line, 0 when there is none
  std::string error;  // why the comment cannot be read ("" when it can)
  int error_line = 0;
};

csv_units_comment units_comment(std::string_view text) {
  csv_units_comment c;
  int number = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    std::string_view line = trim(text.substr(start, end - start));
    start = end + 1;
    if (line.empty() || line.front() != '#') continue;
    line = trim(line.substr(1));
    if (lower(line.substr(0, 6)) != "units:") continue;
    if (c.line != 0) {
      c.error_line = number;
      c.error = "line " + std::to_string(number) + ": a second units comment (the first is on line " +
                std::to_string(c.line) + ")";
      return c;
    }
    c.line = number;
    std::string_view body = trim(line.substr(6));
    if (auto semi = body.find(';'); semi != std::string_view::npos) body = trim(body.substr(0, semi));
    std::vector<std::string_view> parts;
    split_fields(body, parts);
    for (std::string_view part : parts) {
      const std::size_t space = part.find_first_of(" \t");
      const std::string key = lower(trim(part.substr(0, space)));
      const std::string value = space == std::string_view::npos ? std::string() : std::string(trim(part.substr(space)));
      solver::length_unit lu;
      solver::speed_unit su;
      if (key == "length" && detail::length_unit_of(value, lu)) c.length = value;
      else if (key == "speed" && detail::speed_unit_of(value, su)) c.speed = value;
      else {
        c.error_line = number;
        c.error = "line " + std::to_string(number) + ": the units comment must read \"# units: length m|ft, speed " +
                  "m/s|ft/s|kt\", found \"" + detail::printable(part) + "\"";
        return c;
      }
    }
  }
  return c;
}

}  // namespace

parsed_windfield windfield_from_csv(std::string_view text, const std::string& length, const std::string& speed,
                                    const std::string& name) {
  parsed_windfield r;
  // Units: the request's, else the file's comment, else m and m/s; a request
  // that contradicts the comment is refused rather than silently winning.
  const csv_units_comment comment = units_comment(text);
  if (!comment.error.empty()) {
    r.errors.push_back({"/csv/line/" + std::to_string(comment.error_line), comment.error});
    return r;
  }
  auto disagree = [&](const char* key, const std::string& asked, const std::string& stated) {
    if (asked.empty() || stated.empty() || asked == stated) return;
    r.errors.push_back({std::string("/units/") + key,
                        std::string("the request says ") + key + "=" + detail::printable(asked) +
                            " but the CSV's units comment (line " + std::to_string(comment.line) + ") says " + key +
                            " " + stated + "; leave the parameter out or make the two agree"});
  };
  disagree("length", length, comment.length);
  disagree("speed", speed, comment.speed);
  if (!r.errors.empty()) return r;
  const std::string length_name = !length.empty() ? length : !comment.length.empty() ? comment.length : "m";
  const std::string speed_name = !speed.empty() ? speed : !comment.speed.empty() ? comment.speed : "m/s";
  solver::length_unit lu;
  solver::speed_unit su;
  if (!detail::length_unit_of(length_name, lu))
    r.errors.push_back({"/units/length", std::string("must be one of ") + length_names + " (found '" +
                                             detail::printable(length_name) + "')"});
  if (!detail::speed_unit_of(speed_name, su))
    r.errors.push_back({"/units/speed", std::string("must be one of ") + speed_names + " (found '" +
                                            detail::printable(speed_name) + "')"});
  check_name(name, "/name", r.errors);
  if (!r.errors.empty()) return r;

  auto fail_line = [&](int line, const std::string& what) {
    r.errors.push_back({"/csv/line/" + std::to_string(line), "line " + std::to_string(line) + ": " + what});
    return r;
  };
  auto fail = [&](const std::string& what) {
    r.errors.push_back({"/csv", what});
    return r;
  };

  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM
  int column[4] = {-1, -1, -1, -1};  // x, z, u, w -> field index
  std::size_t field_count = 0;
  bool have_header = false;
  std::vector<csv_node> nodes;
  std::vector<std::string_view> fields;
  int number = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    const std::string_view line = trim(text.substr(start, end - start));
    start = end + 1;
    if (line.empty() || line.front() == '#') continue;
    if (line.find('\0') != std::string_view::npos) return fail_line(number, "contains a NUL byte (not a text file?)");
    split_fields(line, fields);
    if (!have_header) {
      static const char* names[4] = {"x", "z", "u", "w"};
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string f = lower(fields[i]);
        const auto* it = std::find_if(std::begin(names), std::end(names), [&](const char* n) { return f == n; });
        if (it == std::end(names)) {
          double ignored;
          if (parse_double(fields[i], ignored))
            return fail_line(number, "expected a header naming the columns x, z, u, w (in any order), found \"" +
                                         detail::printable(line) + "\"");
          return fail_line(number, "unknown column '" + detail::printable(fields[i]) + "' (the columns are x, z, u, w)");
        }
        const auto k = static_cast<std::size_t>(it - std::begin(names));
        if (column[k] >= 0) return fail_line(number, std::string("column '") + names[k] + "' appears twice");
        column[k] = static_cast<int>(i);
      }
      for (std::size_t k = 0; k < 4; ++k)
        if (column[k] < 0) return fail_line(number, std::string("the header has no column '") + names[k] + "'");
      field_count = fields.size();
      have_header = true;
      continue;
    }
    if (nodes.size() == detail::max_field_nodes)
      return fail_line(number, "more than 250000 nodes (the limit of a wind field)");
    if (fields.size() != field_count)
      return fail_line(number, "expected " + std::to_string(field_count) + " comma-separated values, found " +
                                   std::to_string(fields.size()));
    static const char* names[4] = {"x", "z", "u", "w"};
    double v[4];
    for (int k = 0; k < 4; ++k) {
      const std::string_view f = fields[static_cast<std::size_t>(column[k])];
      if (!parse_double(f, v[k])) return fail_line(number, std::string(names[k]) + ": expected a number, found \"" + detail::printable(f) + "\"");
      if (!std::isfinite(v[k])) return fail_line(number, std::string(names[k]) + " is not a finite number");
      const double limit = k < 2 ? detail::max_field_position : detail::max_field_wind;
      if (std::abs(v[k]) > limit)
        return fail_line(number, std::string(names[k]) + " = " + num(v[k]) + " is out of range (at most " +
                                     num(limit) + " in magnitude)");
    }
    nodes.push_back({v[0], v[1], v[2], v[3], number});
  }
  if (!have_header) return fail("no header line: expected the columns x, z, u, w, then one line per grid node");
  if (nodes.empty()) return fail("no data lines after the header");

  axis ax, az;
  double bad = 0.0;
  std::vector<double> xs, zs;
  xs.reserve(nodes.size());
  zs.reserve(nodes.size());
  for (const auto& n : nodes) {
    xs.push_back(n.x);
    zs.push_back(n.z);
  }
  for (int k = 0; k < 2; ++k) {
    const std::string why = regular_axis(k == 0 ? xs : zs, k == 0 ? "x" : "z", k == 0 ? ax : az, bad);
    if (why.empty()) continue;
    if ((k == 0 ? ax : az).count < 2) return fail(why);
    for (const auto& n : nodes)
      if ((k == 0 ? n.x : n.z) == bad) return fail_line(n.line, why);
    return fail(why);
  }
  if (ax.count > detail::max_field_side || az.count > detail::max_field_side)
    return fail("at most 100000 distinct values per axis (found " + std::to_string(ax.count) + " x and " +
                std::to_string(az.count) + " z)");

  // Grid index of every node; sorted, duplicates are adjacent and a missing
  // node is the first gap.
  struct keyed {
    std::uint64_t key;
    int line;
    std::size_t node;
  };
  std::vector<keyed> keys;
  keys.reserve(nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto i = static_cast<std::uint64_t>(std::llround((nodes[k].x - ax.origin) / ax.step));
    const auto j = static_cast<std::uint64_t>(std::llround((nodes[k].z - az.origin) / az.step));
    keys.push_back({j * static_cast<std::uint64_t>(ax.count) + i, nodes[k].line, k});
  }
  std::sort(keys.begin(), keys.end(),
            [](const keyed& a, const keyed& b) { return a.key < b.key || (a.key == b.key && a.line < b.line); });
  for (std::size_t k = 1; k < keys.size(); ++k)
    if (keys[k].key == keys[k - 1].key) {
      const csv_node& n = nodes[keys[k].node];
      return fail_line(keys[k].line, "duplicate node x = " + num(n.x) + ", z = " + num(n.z) + " (first at line " +
                                         std::to_string(keys[k - 1].line) + ")");
    }
  const auto total = static_cast<std::uint64_t>(ax.count) * static_cast<std::uint64_t>(az.count);
  if (keys.size() != total) {
    std::uint64_t missing = keys.size();  // if no gap below, the first one past the end
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (keys[k].key != k) {
        missing = k;
        break;
      }
    const auto i = missing % static_cast<std::uint64_t>(ax.count), j = missing / static_cast<std::uint64_t>(ax.count);
    return fail("no node at x = " + num(ax.origin + static_cast<double>(i) * ax.step) +
                ", z = " + num(az.origin + static_cast<double>(j) * az.step) + ": the distinct values make a " +
                std::to_string(ax.count) + " x " + std::to_string(az.count) + " grid (" + std::to_string(total) +
                " nodes) and every node must appear once; found " + std::to_string(keys.size()));
  }

  json u = json::array(), w = json::array();
  for (const auto& k : keys) {
    u.push_back(nodes[k.node].u);
    w.push_back(nodes[k.node].w);
  }
  r.normalized = document_of(name, length_name, speed_name, ax.origin, az.origin, ax.step, az.step, ax.count,
                             az.count, std::move(u), std::move(w));
  return r;
}

}  // namespace shearfoil::contract
