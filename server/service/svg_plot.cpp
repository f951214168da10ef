// SVG line plots of sweep tables (see svg_plot.hpp).
#include "service/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "service/svg_text.hpp"

namespace shearfoil::server {

namespace {

using svg::decimals_for;
using svg::fixed;
using svg::nice_step;
using svg::xml_escape;

const double nan = std::numeric_limits<double>::quiet_NaN();

// Colour-blind-friendly categorical palette (Okabe-Ito, without yellow).
const char* const palette[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                               "#56b4e9", "#e69f00", "#000000", "#7f7f7f"};
const char* colour_of(int i) {
  if (i < 0) return "#666666";
  return palette[static_cast<std::size_t>(i) % (sizeof palette / sizeof palette[0])];
}

// An axis range padded to nice ticks.
struct axis {
  double lo = 0, hi = 1, step = 0.2;
};

axis nice_axis(double lo, double hi, int ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0;
    hi = 1;
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(std::abs(hi) * 0.1, 0.1);
    lo -= pad;
    hi += pad;
  }
  axis a;
  a.step = nice_step(hi - lo, ticks);
  a.lo = std::floor(lo / a.step + 1e-9) * a.step;
  a.hi = std::ceil(hi / a.step - 1e-9) * a.step;
  if (a.hi - a.lo < a.step) a.hi = a.lo + a.step;
  return a;
}

struct attr_writer {
  std::string& s;
  void line(double x1, double y1, double x2, double y2, const std::string& extra = {}) {
    s += "<line x1=\"" + fixed(x1, 1) + "\" y1=\"" + fixed(y1, 1) + "\" x2=\"" + fixed(x2, 1) + "\" y2=\"" +
         fixed(y2, 1) + "\"" + extra + "/>\n";
  }
  void text(double x, double y, const std::string& anchor, const std::string& content, const std::string& extra = {}) {
    s += "<text x=\"" + fixed(x, 1) + "\" y=\"" + fixed(y, 1) + "\" text-anchor=\"" + anchor + "\"" + extra + ">" +
         xml_escape(content) + "</text>\n";
  }
};

}  // namespace

std::string render_plot_svg(const plot_figure& f) {
  // Geometry in SVG user units (pixels): panels stacked in a column, the
  // legend to the right of them.
  const double left = 84, plot_width = 560, legend_width = 170;
  const double top = f.subtitle.empty() ? 48 : 64, panel_height = 240, gap = 56, bottom_margin = 56;
  const double width = left + plot_width + 24 + legend_width + 12;
  const std::size_t n_panels = std::max<std::size_t>(f.panels.size(), 1);
  const double height = top + n_panels * panel_height + (n_panels - 1) * gap + bottom_margin;
  const double right = left + plot_width;

  // Shared x range over every finite point.
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo;
  for (const auto& p : f.panels)
    for (const auto& c : p.series)
      for (std::size_t i = 0; i < c.x.size() && i < c.y.size(); ++i)
        if (std::isfinite(c.x[i]) && std::isfinite(c.y[i])) {
          xlo = std::min(xlo, c.x[i]);
          xhi = std::max(xhi, c.x[i]);
        }
  const axis ax = nice_axis(xlo, xhi, 8);
  const int xdec = decimals_for(ax.step);
  auto px = [&](double x) { return left + plot_width * (x - ax.lo) / (ax.hi - ax.lo); };

  std::string s;
  attr_writer w{s};
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + fixed(width, 0) + "\" height=\"" +
       fixed(height, 0) + "\" viewBox=\"0 0 " + fixed(width, 0) + " " + fixed(height, 0) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<title>" + xml_escape(f.title) + "</title>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + fixed(width, 0) + "\" height=\"" + fixed(height, 0) + "\" fill=\"white\"/>\n";
  w.text((left + right) / 2, 24, "middle", f.title, " font-size=\"15\"");
  if (!f.subtitle.empty()) w.text((left + right) / 2, 42, "middle", f.subtitle, " fill=\"#555\"");

  for (std::size_t k = 0; k < f.panels.size(); ++k) {
    const plot_panel& p = f.panels[k];
    const double ptop = top + k * (panel_height + gap), pbottom = ptop + panel_height;
    double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
    for (const auto& c : p.series)
      for (std::size_t i = 0; i < c.x.size() && i < c.y.size(); ++i)
        if (std::isfinite(c.x[i]) && std::isfinite(c.y[i])) {
          ylo = std::min(ylo, c.y[i]);
          yhi = std::max(yhi, c.y[i]);
        }
    const axis ay = nice_axis(ylo, yhi, 6);
    const int ydec = decimals_for(ay.step);
    auto py = [&](double y) {
      const double f = (y - ay.lo) / (ay.hi - ay.lo);
      return p.y_reversed ? ptop + panel_height * f : pbottom - panel_height * f;
    };

    s += "<g class=\"panel\" id=\"panel-" + std::to_string(k) + "\">\n";
    // Grid, ticks and tick labels.
    s += "<g class=\"x-axis\" stroke=\"#ddd\" stroke-width=\"1\">\n";
    const int nx = static_cast<int>(std::lround((ax.hi - ax.lo) / ax.step));
    for (int i = 0; i <= nx; ++i) {
      const double v = ax.lo + i * ax.step, x = px(v);
      w.line(x, ptop, x, pbottom);
      w.line(x, pbottom, x, pbottom + 5, " stroke=\"#000\"");
      w.text(x, pbottom + 18, "middle", fixed(v, xdec), " stroke=\"none\" fill=\"#000\"");
    }
    s += "</g>\n<g class=\"y-axis\" stroke=\"#ddd\" stroke-width=\"1\">\n";
    const int ny = static_cast<int>(std::lround((ay.hi - ay.lo) / ay.step));
    for (int i = 0; i <= ny; ++i) {
      const double v = ay.lo + i * ay.step, y = py(v);
      w.line(left, y, right, y);
      w.line(left - 5, y, left, y, " stroke=\"#000\"");
      w.text(left - 8, y + 4, "end", fixed(v, ydec), " stroke=\"none\" fill=\"#000\"");
    }
    s += "</g>\n";
    if (ay.lo < 0 && ay.hi > 0) w.line(left, py(0), right, py(0), " stroke=\"#888\"");
    s += "<rect x=\"" + fixed(left, 1) + "\" y=\"" + fixed(ptop, 1) + "\" width=\"" + fixed(plot_width, 1) +
         "\" height=\"" + fixed(panel_height, 1) + "\" fill=\"none\" stroke=\"#000\"/>\n";
    const double ymid = (ptop + pbottom) / 2;
    w.text(24, ymid, "middle", p.y_label, " transform=\"rotate(-90 24 " + fixed(ymid, 1) + ")\"");
    w.text((left + right) / 2, pbottom + 38, "middle", f.x_label);

    // The curves: one <g class="series"> each; a run of finite points is one
    // polyline, a non-finite value ends the run.
    for (const auto& c : p.series) {
      s += "<g class=\"series" + std::string(c.dashed ? " dashed" : "") + "\" data-label=\"" + xml_escape(c.label) +
           "\" fill=\"none\" stroke=\"" + colour_of(c.colour) + "\" stroke-width=\"" + (c.dashed ? "1.4" : "1.8") +
           "\"" + (c.dashed ? " stroke-dasharray=\"6 4\"" : "") + ">\n";
      std::string points, dots;
      auto flush = [&] {
        if (!points.empty()) s += "<polyline points=\"" + points + "\"/>\n";
        points.clear();
      };
      for (std::size_t i = 0; i < c.x.size() && i < c.y.size(); ++i) {
        if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i])) {
          flush();
          continue;
        }
        const std::string X = fixed(px(c.x[i]), 2), Y = fixed(py(c.y[i]), 2);
        if (!points.empty()) points += ' ';
        points += X + "," + Y;
        if (c.markers && !c.dashed)
          dots += "<circle cx=\"" + X + "\" cy=\"" + Y + "\" r=\"2.2\" fill=\"" + colour_of(c.colour) +
                  "\" stroke=\"none\"/>\n";
      }
      flush();
      s += dots;
      s += "</g>\n";
    }
    s += "</g>\n";
  }
  if (f.panels.empty()) w.text((left + right) / 2, top + panel_height / 2, "middle", "no data", " fill=\"#555\"");

  // Legend, right of the panels.
  if (!f.legend.empty()) {
    const double lx = right + 24, ly = top;
    const double lh = 14 + 20.0 * f.legend.size();
    s += "<g id=\"legend\">\n";
    s += "<rect x=\"" + fixed(lx, 1) + "\" y=\"" + fixed(ly, 1) + "\" width=\"" + fixed(legend_width, 1) +
         "\" height=\"" + fixed(lh, 1) + "\" fill=\"white\" stroke=\"#999\"/>\n";
    for (std::size_t i = 0; i < f.legend.size(); ++i) {
      const auto& e = f.legend[i];
      const double y = ly + 17 + 20.0 * i;
      w.line(lx + 10, y, lx + 38, y,
             std::string(" stroke=\"") + colour_of(e.colour) + "\" stroke-width=\"2\"" +
                 (e.dashed ? " stroke-dasharray=\"6 4\"" : ""));
      w.text(lx + 46, y + 4, "start", e.label);
    }
    s += "</g>\n";
  }
  s += "</svg>\n";
  return s;
}

// ------------------------------------------------------------ sweep tables

namespace {

// Column `name` of a table as doubles (null and non-numbers -> NaN); empty
// when the table has no such column.
std::vector<double> column(const nlohmann::json& table, const std::string& name) {
  std::vector<double> out;
  const auto& cols = table["columns"];
  std::size_t index = cols.size();
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i].is_string() && cols[i].get<std::string>() == name) index = i;
  if (index == cols.size()) return out;
  for (const auto& row : table["rows"]) {
    if (row.is_array() && index < row.size() && row[index].is_number()) out.push_back(row[index].get<double>());
    else out.push_back(nan);
  }
  return out;
}

std::string unit_of(const nlohmann::json& table, const std::string& name) {
  auto u = table.find("units");
  if (u == table.end() || !u->is_object()) return {};
  auto it = u->find(name);
  return it != u->end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::string number_text(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "NACA 2412" or the airfoil type, from the echoed case.
std::string airfoil_label(const nlohmann::json& c) {
  auto a = c.find("airfoil");
  if (a == c.end() || !a->is_object()) return {};
  if (auto code = a->find("code"); code != a->end() && code->is_string()) return "NACA " + code->get<std::string>();
  if (auto name = a->find("name"); name != a->end() && name->is_string()) return name->get<std::string>();
  auto t = a->find("type");
  return t != a->end() && t->is_string() ? t->get<std::string>() : std::string();
}

const char* const prime = "\xE2\x80\xB2";   // U+2032
const char* const alpha = "\xCE\xB1";       // U+03B1

}  // namespace

std::optional<plot_figure> sweep_figure(const nlohmann::json& result, const std::string& job_label,
                                        std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<plot_figure> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!result.is_object()) return fail("the result is not an object");
  const std::string kind = result.value("kind", std::string());
  auto t = result.find("table");
  if (t == result.end() || !t->is_object() || !(*t)["columns"].is_array() || !(*t)["rows"].is_array())
    return fail("the result has no table");
  const nlohmann::json& table = *t;
  const nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json& c = result.contains("case") && result["case"].is_object() ? result["case"] : empty;

  plot_figure f;
  const std::string airfoil = airfoil_label(c);
  std::string subtitle;
  auto add = [&](const std::string& part) {
    if (part.empty()) return;
    if (!subtitle.empty()) subtitle += ", ";
    subtitle += part;
  };
  add(airfoil);

  if (kind == "flight") {
    const auto x = column(table, "x"), alt = column(table, "altitude");
    const auto cl = column(table, "cl_prime"), cm = column(table, "cm_le_prime");
    const auto clu = column(table, "cl_prime_uniform"), cmu = column(table, "cm_le_prime_uniform");
    if (x.empty() || alt.empty() || cl.empty() || cm.empty())
      return fail("the flight table lacks x, altitude, cl_prime or cm_le_prime");
    const bool uniform = !clu.empty() && !cmu.empty();
    const std::string length = unit_of(table, "x");
    f.title = "Flight through the wind field, " + job_label;
    if (auto a = c.find("alpha_deg"); a != c.end() && a->is_number())
      add(std::string(alpha) + " = " + number_text(a->get<double>()) + "\xC2\xB0");
    if (auto o = c.find("onset"); o != c.end() && o->is_object()) {
      if (auto v = o->find("airspeed"); v != o->end() && v->is_number()) {
        std::string speed;
        if (auto u = o->find("units"); u != o->end() && u->is_object()) speed = u->value("speed", std::string());
        add("V_air = " + number_text(v->get<double>()) + (speed.empty() ? "" : " " + speed));
      }
    }
    f.x_label = "x" + (length.empty() ? std::string() : " (" + length + ")");
    // Altitudes in order of first appearance (rows are altitude-major).
    std::vector<double> altitudes;
    for (double a : alt)
      if (std::isfinite(a) && std::find(altitudes.begin(), altitudes.end(), a) == altitudes.end())
        altitudes.push_back(a);
    plot_panel lift{std::string("Cl") + prime + " (referenced to V_air)", {}};
    plot_panel moment{std::string("Cm,le") + prime + " (referenced to V_air)", {}};
    const std::string alt_unit = unit_of(table, "altitude");
    for (std::size_t k = 0; k < altitudes.size(); ++k) {
      const std::string label = number_text(altitudes[k]) + (alt_unit.empty() ? "" : " " + alt_unit);
      plot_series a{label, {}, {}, static_cast<int>(k)}, b = a, au = a, bu = a;
      au.dashed = bu.dashed = true;
      au.label = bu.label = label + " uniform";
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (alt[i] != altitudes[k]) continue;
        a.x.push_back(x[i]);
        a.y.push_back(cl[i]);
        b.x.push_back(x[i]);
        b.y.push_back(cm[i]);
        if (uniform) {
          au.x.push_back(x[i]);
          au.y.push_back(clu[i]);
          bu.x.push_back(x[i]);
          bu.y.push_back(cmu[i]);
        }
      }
      lift.series.push_back(std::move(a));
      moment.series.push_back(std::move(b));
      if (uniform) {
        lift.series.push_back(std::move(au));
        moment.series.push_back(std::move(bu));
      }
      f.legend.push_back({"altitude " + label, static_cast<int>(k), false});
    }
    if (uniform) f.legend.push_back({"uniform centre wind", -1, true});
    f.panels = {std::move(lift), std::move(moment)};
  } else if (kind == "polar") {
    const auto a = column(table, "alpha_deg"), cl = column(table, "cl"), cm = column(table, "cm_le");
    const auto cm4 = column(table, "cm_c4");
    if (a.empty() || cl.empty() || cm.empty()) return fail("the polar table lacks alpha_deg, cl or cm_le");
    f.title = "Polar, " + job_label;
    f.x_label = std::string(alpha) + " (deg)";
    plot_panel lift{"Cl", {{"Cl", a, cl, 0}}};
    // The moment about the leading edge and about the quarter chord, as
    // airfoil tables give the latter.
    plot_panel moment{cm4.empty() ? "Cm,le" : "Cm", {{"Cm,le", a, cm, 1}}};
    if (!cm4.empty()) moment.series.push_back({"Cm,c/4", a, cm4, 2});
    f.panels = {std::move(lift), std::move(moment)};
    f.legend = {{"Cl", 0, false}, {"Cm,le", 1, false}};
    if (!cm4.empty()) f.legend.push_back({"Cm,c/4", 2, false});
  } else {
    return fail("the result is not a sweep (kind \"" + kind + "\")");
  }
  if (result.value("status", std::string("ok")) == "canceled") add("canceled: partial table");
  f.subtitle = subtitle;
  // Dots mark the stations or angles while they can be told apart.
  for (auto& p : f.panels)
    for (auto& c : p.series) c.markers = c.x.size() <= 60;
  return f;
}

}  // namespace shearfoil::server
