// CSV and SVG renderings of a surface pressure distribution (see cp_output.hpp).
#include "service/cp_output.hpp"

#include "service/svg_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace shearfoil::server {

namespace {

using svg::decimals_for;
using svg::fixed;
using svg::nice_step;
using svg::shortest;
using svg::xml_escape;

bool read_curve(const nlohmann::json& j, surface_curve& out) {
  if (!j.is_object()) return false;
  for (auto [name, vec] : {std::pair{"x", &out.x}, std::pair{"y", &out.y}, std::pair{"cp", &out.cp}}) {
    auto it = j.find(name);
    if (it == j.end() || !it->is_array()) return false;
    for (auto& v : *it) vec->push_back(v.is_number() ? v.get<double>() : std::nan(""));
  }
  return out.x.size() == out.cp.size() && out.y.size() == out.cp.size();
}

}  // namespace

std::optional<cp_distribution> cp_from_result(const nlohmann::json& result) {
  if (!result.is_object()) return std::nullopt;
  auto s = result.find("surface");
  if (s == result.end() || !s->is_object()) return std::nullopt;
  cp_distribution cp;
  if (!s->contains("upper") || !s->contains("lower")) return std::nullopt;
  if (!read_curve((*s)["upper"], cp.upper) || !read_curve((*s)["lower"], cp.lower)) return std::nullopt;
  return cp;
}

nlohmann::json cp_json(const cp_distribution& cp) {
  auto curve = [](const surface_curve& c) { return nlohmann::json{{"x", c.x}, {"y", c.y}, {"cp", c.cp}}; };
  return {{"upper", curve(cp.upper)}, {"lower", curve(cp.lower)}};
}

std::string cp_csv(const cp_distribution& cp) {
  std::string out = "surface,x,y,cp\r\n";
  auto rows = [&](const char* name, const surface_curve& c) {
    for (std::size_t i = 0; i < c.cp.size(); ++i) {
      out += name;
      for (double v : {c.x[i], c.y[i], c.cp[i]}) {
        out += ',';
        out += std::isfinite(v) ? shortest(v) : std::string();
      }
      out += "\r\n";
    }
  };
  rows("upper", cp.upper);
  rows("lower", cp.lower);
  return out;
}

std::string cp_svg(const cp_distribution& cp, const std::string& title, const std::string& subtitle) {
  // Page and plot frame, in SVG user units (pixels).
  const double width = 720, height = 460;
  const double left = 80, right = 690, top = 60, bottom = 400;

  // -Cp range over both surfaces, always including 0.
  double lo = 0, hi = 0;
  for (const auto* c : {&cp.upper, &cp.lower})
    for (double v : c->cp)
      if (std::isfinite(v)) {
        lo = std::min(lo, -v);
        hi = std::max(hi, -v);
      }
  if (hi - lo < 1e-9) {
    lo -= 1;
    hi += 1;
  }
  const double step = nice_step(hi - lo, 6);
  lo = std::floor(lo / step - 1e-9) * step;
  hi = std::ceil(hi / step + 1e-9) * step;
  const int ydec = decimals_for(step);

  auto px = [&](double x) { return left + (right - left) * x; };
  auto py = [&](double minus_cp) { return bottom - (bottom - top) * (minus_cp - lo) / (hi - lo); };

  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + fixed(width, 0) + "\" height=\"" +
       fixed(height, 0) + "\" viewBox=\"0 0 " + fixed(width, 0) + " " + fixed(height, 0) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<title>" + xml_escape(title) + "</title>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + fixed(width, 0) + "\" height=\"" + fixed(height, 0) +
       "\" fill=\"white\"/>\n";
  s += "<text x=\"" + fixed((left + right) / 2, 1) + "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">" +
       xml_escape(title) + "</text>\n";
  if (!subtitle.empty())
    s += "<text x=\"" + fixed((left + right) / 2, 1) + "\" y=\"42\" text-anchor=\"middle\" fill=\"#555\">" +
         xml_escape(subtitle) + "</text>\n";

  // Grid, ticks and tick labels.
  s += "<g id=\"x-axis\" stroke=\"#ccc\" stroke-width=\"1\">\n";
  for (int i = 0; i <= 10; ++i) {
    double x = px(i / 10.0);
    s += "<line x1=\"" + fixed(x, 1) + "\" y1=\"" + fixed(top, 1) + "\" x2=\"" + fixed(x, 1) + "\" y2=\"" +
         fixed(bottom, 1) + "\"/>\n";
    s += "<line x1=\"" + fixed(x, 1) + "\" y1=\"" + fixed(bottom, 1) + "\" x2=\"" + fixed(x, 1) + "\" y2=\"" +
         fixed(bottom + 5, 1) + "\" stroke=\"#000\"/>\n";
    s += "<text x=\"" + fixed(x, 1) + "\" y=\"" + fixed(bottom + 19, 1) +
         "\" text-anchor=\"middle\" stroke=\"none\" fill=\"#000\">" + fixed(i / 10.0, 1) + "</text>\n";
  }
  s += "</g>\n<g id=\"y-axis\" stroke=\"#ccc\" stroke-width=\"1\">\n";
  const int nticks = static_cast<int>(std::lround((hi - lo) / step));
  for (int i = 0; i <= nticks; ++i) {
    double v = lo + i * step;
    double y = py(v);
    s += "<line x1=\"" + fixed(left, 1) + "\" y1=\"" + fixed(y, 1) + "\" x2=\"" + fixed(right, 1) + "\" y2=\"" +
         fixed(y, 1) + "\"/>\n";
    s += "<line x1=\"" + fixed(left - 5, 1) + "\" y1=\"" + fixed(y, 1) + "\" x2=\"" + fixed(left, 1) +
         "\" y2=\"" + fixed(y, 1) + "\" stroke=\"#000\"/>\n";
    s += "<text x=\"" + fixed(left - 8, 1) + "\" y=\"" + fixed(y + 4, 1) +
         "\" text-anchor=\"end\" stroke=\"none\" fill=\"#000\">" + fixed(v, ydec) + "</text>\n";
  }
  s += "</g>\n";
  // Frame, the Cp = 0 line, axis titles.
  s += "<rect x=\"" + fixed(left, 1) + "\" y=\"" + fixed(top, 1) + "\" width=\"" + fixed(right - left, 1) +
       "\" height=\"" + fixed(bottom - top, 1) + "\" fill=\"none\" stroke=\"#000\"/>\n";
  s += "<line x1=\"" + fixed(left, 1) + "\" y1=\"" + fixed(py(0), 1) + "\" x2=\"" + fixed(right, 1) +
       "\" y2=\"" + fixed(py(0), 1) + "\" stroke=\"#666\" stroke-dasharray=\"4 3\"/>\n";
  s += "<text x=\"" + fixed((left + right) / 2, 1) + "\" y=\"" + fixed(bottom + 40, 1) +
       "\" text-anchor=\"middle\">x/c</text>\n";
  s += "<text x=\"22\" y=\"" + fixed((top + bottom) / 2, 1) + "\" text-anchor=\"middle\" transform=\"rotate(-90 22 " +
       fixed((top + bottom) / 2, 1) + ")\">\xE2\x88\x92" "Cp</text>\n";

  // The two surfaces; a non-finite value breaks the line.
  auto curve = [&](const surface_curve& c, const char* id, const char* colour) {
    s += "<g id=\"" + std::string(id) + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.8\">\n";
    std::string points;
    auto flush = [&] {
      if (!points.empty()) s += "<polyline points=\"" + points + "\"/>\n";
      points.clear();
    };
    for (std::size_t i = 0; i < c.cp.size(); ++i) {
      if (!std::isfinite(c.x[i]) || !std::isfinite(c.cp[i])) {
        flush();
        continue;
      }
      if (!points.empty()) points += ' ';
      points += fixed(px(std::clamp(c.x[i], -0.05, 1.05)), 2) + "," + fixed(py(-c.cp[i]), 2);
    }
    flush();
    s += "</g>\n";
  };
  curve(cp.upper, "upper", "#1f5fbf");
  curve(cp.lower, "lower", "#c8342b");

  // Legend, top right inside the frame.
  const double lx = right - 130, ly = top + 12;
  s += "<g id=\"legend\">\n";
  s += "<rect x=\"" + fixed(lx - 8, 1) + "\" y=\"" + fixed(ly - 10, 1) +
       "\" width=\"130\" height=\"44\" fill=\"white\" stroke=\"#999\"/>\n";
  s += "<line x1=\"" + fixed(lx, 1) + "\" y1=\"" + fixed(ly, 1) + "\" x2=\"" + fixed(lx + 24, 1) + "\" y2=\"" +
       fixed(ly, 1) + "\" stroke=\"#1f5fbf\" stroke-width=\"2\"/>\n";
  s += "<text x=\"" + fixed(lx + 30, 1) + "\" y=\"" + fixed(ly + 4, 1) + "\">upper surface</text>\n";
  s += "<line x1=\"" + fixed(lx, 1) + "\" y1=\"" + fixed(ly + 20, 1) + "\" x2=\"" + fixed(lx + 24, 1) +
       "\" y2=\"" + fixed(ly + 20, 1) + "\" stroke=\"#c8342b\" stroke-width=\"2\"/>\n";
  s += "<text x=\"" + fixed(lx + 30, 1) + "\" y=\"" + fixed(ly + 24, 1) + "\">lower surface</text>\n";
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace shearfoil::server
