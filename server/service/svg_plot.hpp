// Line plots of sweep tables as SVG (GET /v1/jobs/{id}/plot.svg):
// a flight as Cl' and Cm_le' against x, one curve per altitude, dashed curves
// for the uniform-centre-wind comparison (the seed's Figs. 5.16-5.18); a polar
// as Cl, and Cm_le beside Cm_c/4, against alpha. Panels are stacked and share the x range;
// each has a frame, grid, ticks with labels and an axis title, and the figure
// has a legend. A null (failed row) breaks its curve. All text is escaped;
// the output is a self-contained SVG 1.1 document (well-formed XML).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace shearfoil::server {

struct plot_series {
  std::string label;          // legend text, e.g. "250 ft"
  std::vector<double> x, y;   // same length; a non-finite value breaks the line
  int colour = 0;             // index into the palette
  bool dashed = false;        // comparison curve
  bool markers = true;        // a dot at every finite point (solid curves)
};

struct plot_panel {
  std::string y_label;
  std::vector<plot_series> series;
  bool y_reversed = false;  // values grow downwards (Cp plots: suction up)
};

struct legend_entry {
  std::string label;
  int colour = 0;   // -1: neutral grey
  bool dashed = false;
};

struct plot_figure {
  std::string title, subtitle, x_label;
  std::vector<plot_panel> panels;     // top to bottom
  std::vector<legend_entry> legend;
};

// Renders the figure. Never throws for odd data: empty series, a single
// point or all-null values still give a valid (possibly empty) plot.
std::string render_plot_svg(const plot_figure& figure);

// The figure of a sweep result document ({"kind": "flight" | "polar",
// "table": {columns, units, rows}, "case": ...}); `job_label` goes into the
// title ("job 12"). nullopt (with `why`) when the document is not a sweep
// result or its table lacks the columns to plot.
std::optional<plot_figure> sweep_figure(const nlohmann::json& result, const std::string& job_label,
                                        std::string* why = nullptr);

}  // namespace shearfoil::server
