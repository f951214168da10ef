// Geometry stage: NACA 4-digit sections (eqs. 4.2-4.4) and 5-digit sections
// (Abbott & von Doenhoff's mean lines, below), Joukowski sections
// (JOUKAR), user coordinates splined and re-paneled, panel orientation and
// control points (PANEL, CNTCORD), and the zero-lift angle (ZLANGL, JOUKAR).
#include "shearfoil/solver/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace shearfoil::solver {
namespace {

constexpr double pi = std::numbers::pi;

// Natural cubic spline y(t) through (t_i, y_i), t strictly increasing.
class cubic_spline {
 public:
  cubic_spline() = default;
  cubic_spline(std::vector<double> t, std::vector<double> y) : t_(std::move(t)), y_(std::move(y)) {
    const std::size_t n = t_.size();
    m_.assign(n, 0.0);
    if (n < 3) return;
    // Tridiagonal system for the second derivatives (natural end conditions).
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 0.0), r(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
      a[i] = h0 / 6.0;
      b[i] = (h0 + h1) / 3.0;
      c[i] = h1 / 6.0;
      r[i] = (y_[i + 1] - y_[i]) / h1 - (y_[i] - y_[i - 1]) / h0;
    }
    for (std::size_t i = 1; i < n; ++i) {
      const double w = a[i] / b[i - 1];
      b[i] -= w * c[i - 1];
      r[i] -= w * r[i - 1];
    }
    m_[n - 1] = r[n - 1] / b[n - 1];
    for (std::size_t i = n - 1; i-- > 0;) m_[i] = (r[i] - c[i] * m_[i + 1]) / b[i];
  }
  double operator()(double t) const { return eval(t, 0); }
  double derivative(double t) const { return eval(t, 1); }
  double front() const { return t_.front(); }
  double back() const { return t_.back(); }

 private:
  double eval(double t, int order) const {
    const std::size_t n = t_.size();
    std::size_t k = std::upper_bound(t_.begin(), t_.end(), t) - t_.begin();
    k = std::clamp<std::size_t>(k, 1, n - 1);
    const double h = t_[k] - t_[k - 1];
    const double A = (t_[k] - t) / h, B = (t - t_[k - 1]) / h;
    if (order == 0)
      return A * y_[k - 1] + B * y_[k] + ((A * A * A - A) * m_[k - 1] + (B * B * B - B) * m_[k]) * h * h / 6.0;
    return (y_[k] - y_[k - 1]) / h + (-(3 * A * A - 1) * m_[k - 1] + (3 * B * B - 1) * m_[k]) * h / 6.0;
  }
  std::vector<double> t_, y_, m_;
};

// Golden-section minimisation of f on [a, b].
template <class F>
double golden_min(F f, double a, double b, int iters = 200) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < iters && std::abs(b - a) > 1e-15; ++i) {
    if (fc < fd) { b = d; d = c; fd = fc; c = b - g * (b - a); fc = f(c); }
    else { a = c; c = d; fc = fd; d = a + g * (b - a); fd = f(d); }
  }
  return 0.5 * (a + b);
}

// Cosine spacing from 0 to 1 in n steps: s_k = (1 - cos(k pi / n)) / 2.
double cosine_fraction(int k, int n) { return 0.5 * (1.0 - std::cos(pi * k / n)); }

airfoil_nodes make_naca4(const naca4& n, int lower, int upper) {
  if (!(n.thickness > 0.0 && n.thickness <= 0.5)) throw std::invalid_argument("airfoil.thickness: must be in (0, 0.5]");
  if (n.camber < 0.0 || n.camber > 0.2) throw std::invalid_argument("airfoil.camber: must be in [0, 0.2]");
  if (n.camber > 0.0 && !(n.camber_position > 0.0 && n.camber_position < 1.0))
    throw std::invalid_argument("airfoil.camber_position: must be in (0, 1) when camber > 0");
  // standard_closed: the published thickness minus the linear ramp x * y_t(1),
  // which closes the section at x = 1 into a sharp trailing edge. The ramp adds
  // no curvature, so the surface stays as smooth as the published one up to the
  // trailing edge, and it moves the surface by at most y_t(1) = 0.0021 t/0.2
  // (0.126 % chord for t = 0.12, at x = 1, less in proportion to x upstream).
  // The seed instead moves only the last point onto (1, 0): a notch whose depth
  // is fixed while the last panel shrinks as the panels are refined, so the
  // trailing-edge Cp oscillated and grew with N (upper Cp 0.16, -0.10, 0.60 on
  // the last three panels at N = 100; -0.37, -1.72, 0.89 at N = 400).
  const double te_half_thickness =
      n.trailing_edge == naca_trailing_edge::standard_closed ? naca4_thickness(n, 1.0) : 0.0;
  auto surface_point = [&](double x, bool up) {
    const double yt = naca4_thickness(n, x) - te_half_thickness * x, yc = naca4_camber(n, x);
    const double d = std::atan(naca4_camber_slope(n, x));
    return up ? vec2{x - yt * std::sin(d), yc + yt * std::cos(d)} : vec2{x + yt * std::sin(d), yc - yt * std::cos(d)};
  };
  airfoil_nodes a;
  a.lower = lower;
  a.upper = upper;
  // Lower surface TE -> LE: x = 0.5 (1 + cos theta), theta from 0 to pi (eq. 4.5).
  for (int k = 0; k <= lower; ++k) {
    const double x = 1.0 - cosine_fraction(k, lower);
    a.nodes.push_back(surface_point(x, false));
  }
  for (int k = 1; k <= upper; ++k) {
    const double x = cosine_fraction(k, upper);
    a.nodes.push_back(surface_point(x, true));
  }
  // Both ends are (1, 0) already; set them exactly (SHAPE: XU = XL = 1, YU = YL = 0).
  a.nodes.front() = {1.0, 0.0};
  a.nodes.back() = {1.0, 0.0};
  a.nodes[lower] = {0.0, 0.0};
  a.zero_lift_angle = naca4_zero_lift_angle(n);
  return a;
}

airfoil_nodes make_joukowski(const joukowski& j, int lower, int upper) {
  const joukowski_map m = make_joukowski_map(j);
  airfoil_nodes a;
  a.lower = lower;
  a.upper = upper;
  // Circle angles decrease monotonically from theta_te + 2 pi (TE, lower side)
  // through theta_le to theta_te (TE, upper side), equal steps on each surface
  // as in JOUKAR; on the circle this is the cosine spacing of eq. 4.5 (and it
  // gave smaller Cp errors than cosine spacing in x, checked against the exact
  // solution).
  //
  // A cambered section splits the circle unequally (upper span theta_le -
  // theta_te != pi), so equal steps differ between the surfaces and the two
  // trailing-edge panels, which lie almost on top of each other at the cusp,
  // differ in length (by 24 % for the seed's cambered section). Their control
  // points then sit at different distances from the edge, each a small fraction
  // of a panel length off the other panel, and the Kutta pair's speed came out
  // 5 % low (Cp 0.30
  // against 0.20 exact at 400 panels, a jump that does not shrink). So the step
  // in circle angle per panel is made equal on both surfaces at the trailing
  // edge, h, and grows linearly in panel index towards the leading edge on the
  // surface with the larger span: angle from the edge = span (A u + (1 - A) u^2),
  // u = panel index / panels from the edge, A = h panels / span <= 1. For a
  // symmetric section and equal panel counts this is the equal-step spacing.
  const double span_low = m.theta_te + 2.0 * pi - m.theta_le, span_up = m.theta_le - m.theta_te;
  const double h = std::min(span_low / lower, span_up / upper);
  auto from_edge = [](double span, double step, int panels, double u) {
    const double lin = step * panels / span;
    return span * (lin * u + (1.0 - lin) * u * u);
  };
  const double t_low = m.theta_te + 2.0 * pi;
  for (int k = 0; k <= lower; ++k)
    a.nodes.push_back(m.point(t_low - from_edge(span_low, h, lower, static_cast<double>(k) / lower)));
  for (int k = 1; k <= upper; ++k)
    a.nodes.push_back(m.point(m.theta_te + from_edge(span_up, h, upper, static_cast<double>(upper - k) / upper)));
  a.nodes.front() = {1.0, 0.0};
  a.nodes.back() = {1.0, 0.0};
  a.zero_lift_angle = m.theta_te;  // = -beta
  return a;
}

// Inverse of a monotone function on [a, b] by bisection: the t with f(t) = v,
// f(a) <= v <= f(b).
template <class F>
double monotone_inverse(F f, double v, double a, double b) {
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (a + b);
    (f(m) < v ? a : b) = m;
  }
  return 0.5 * (a + b);
}

// The contour of user coordinates as a parametric cubic spline r(s) through
// the given points, s their cumulative chord length (Selig order: s = 0 at the
// trailing edge on the upper side, s_le at the leading edge, s_end back at the
// trailing edge on the lower side), in the frame of the file.
struct coordinate_contour {
  cubic_spline x, y;
  double s_le = 0.0, s_end = 0.0;
  vec2 te, le;
  vec2 at(double s) const { return {x(s), y(s)}; }
};

coordinate_contour spline_coordinates(const coordinates& c) {
  std::vector<vec2> p;
  for (const vec2& q : c.points) {
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) throw std::invalid_argument("airfoil.points: values must be finite");
    if (!p.empty() && std::hypot(q.x - p.back().x, q.y - p.back().y) < 1e-12) continue;  // drop repeats
    p.push_back(q);
  }
  if (p.size() < 5) throw std::invalid_argument("airfoil.points: need at least 5 distinct points");
  // The trailing edge is the midpoint of the two end points. An open trailing
  // edge stays open in the spline (the shape as given, whose mean line ends
  // there); only the end nodes of the paneling are moved onto it, as the
  // built-in NACA sections close their open trailing edge.
  const vec2 te{0.5 * (p.front().x + p.back().x), 0.5 * (p.front().y + p.back().y)};
  std::vector<double> s(p.size(), 0.0), xs(p.size()), ys(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    xs[i] = p[i].x;
    ys[i] = p[i].y;
    if (i) s[i] = s[i - 1] + std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  }
  for (std::size_t i = 1; i < s.size(); ++i)
    if (!(s[i] > s[i - 1])) throw std::invalid_argument("airfoil.points: repeated points");
  coordinate_contour k{cubic_spline(s, xs), cubic_spline(s, ys), 0.0, s.back(), te, {}};
  // Leading edge: the contour point farthest from the trailing edge, where the
  // surface is normal to the line from the trailing edge (as XFOIL's LEFIND).
  auto neg_dist = [&](double t) { return -std::hypot(k.x(t) - te.x, k.y(t) - te.y); };
  std::size_t far = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (neg_dist(s[i]) < neg_dist(s[far])) far = i;
  const double lo = s[far > 0 ? far - 1 : 0], hi = s[std::min(far + 1, s.size() - 1)];
  k.s_le = golden_min(neg_dist, lo, hi);
  k.le = k.at(k.s_le);
  if (!(k.s_le > 0.0 && k.s_le < k.s_end)) throw std::invalid_argument("airfoil.points: no leading edge between the trailing-edge ends");
  return k;
}

// Node parameters of one surface, from the leading edge (s_from) to the
// trailing edge (s_to), with n panels: cosine spacing (eq. 4.5) in the
// distance travelled along the chord line, u(s) = int |d xi/ds| ds, where
// xi is the projection of r(s) - r_le onto the chord (0 at the leading edge,
// 1 at the trailing edge). For a surface whose xi grows monotonically this is
// exactly the cosine spacing in x/c of the built-in sections, so the nodes
// cluster at both ends but the leading-edge panels follow the nose radius
// (about sqrt(2 r_le) pi / 2n long) rather than shrinking as 1/n^2, which is
// what cosine spacing in arc length does and what made the leading-edge Cp
// oscillate. A stretch that runs backwards (a hooked surface) still counts,
// through |d xi/ds|, so u is monotone and every part of the surface gets nodes.
std::vector<double> surface_nodes(const coordinate_contour& k, double s_from, double s_to, int n) {
  const double cx = k.te.x - k.le.x, cy = k.te.y - k.le.y, c2 = cx * cx + cy * cy;
  auto xi = [&](double s) { return ((k.x(s) - k.le.x) * cx + (k.y(s) - k.le.y) * cy) / c2; };
  // Tabulate u(s) on sub-intervals fine enough to hold at most one turning
  // point of xi each; within one, u moves with |xi - xi(start)| exactly.
  const int m = 4000;
  std::vector<double> sm(m + 1), um(m + 1, 0.0);
  for (int i = 0; i <= m; ++i) sm[i] = s_from + (s_to - s_from) * i / m;
  for (int i = 1; i <= m; ++i) um[i] = um[i - 1] + std::abs(xi(sm[i]) - xi(sm[i - 1]));
  if (!(um[m] > 0.0)) throw std::invalid_argument("airfoil.points: degenerate surface");
  std::vector<double> out(n + 1);
  out[0] = s_from;
  out[n] = s_to;
  int i = 0;
  for (int j = 1; j < n; ++j) {
    const double target = um[m] * cosine_fraction(j, n);
    while (i + 1 < m && um[i + 1] < target) ++i;
    const double s0 = sm[i], ds = sm[i + 1] - sm[i], x0 = xi(s0), u0 = um[i];
    out[j] = s0 + ds * monotone_inverse([&](double f) { return u0 + std::abs(xi(s0 + ds * f) - x0); }, target, 0.0, 1.0);
  }
  return out;
}

// Thin-airfoil zero-lift angle of user coordinates (radians, in the frame
// made by `frame`), computed as for the built-in NACA sections
// (thin_airfoil_zero_lift_angle, ZLANGL) on a mean line rebuilt from the
// surfaces. The NACA sections lay the half thickness off normal to the mean
// line, so the mean line is where a normal to it meets the two surfaces at
// equal distances; the midpoints of the two surfaces at equal chordwise
// distance miss it by about the thickness times its slope times the camber
// slope (0.04 deg of zero-lift angle for the NACA 2412). One corrector pass
// takes the normals of that first mean line and moves each station to the
// midpoint of where its normal meets the two surfaces (slid back along the
// mean line to the station): 0.001 deg from the closed form for the 2412.
// Repeating it does not converge near the nose, where a station closer to
// the nose than the nose radius amplifies the slope error of its neighbours.
// The mean line runs from its front end (where its extension meets the
// contour: within 5e-4 chord of the NACA nose point x = 0, which lies 0.0016
// below the leading edge of the 2412) to the
// trailing edge, the midpoint of the file's two end points; the stations are
// at most 64 (cosine spacing, the last 6e-4 chord from the trailing edge),
// because the thin-airfoil weight grows as 1/sqrt(1 - x) there and an open
// trailing edge's two ends, offset by the gap times the camber slope, make
// stations closer than that unreliable (0.05 deg off at 200 stations).
template <class Frame>
double coordinate_zero_lift_angle(const coordinate_contour& k, Frame frame) {
  const vec2 le = frame(k.le), te = frame(k.te);
  const double cx = te.x - le.x, cy = te.y - le.y, c2 = cx * cx + cy * cy;
  // Chord-line coordinates: xi along (0 at le, 1 at te), eta normal (up).
  auto local = [&](double s) {
    const vec2 q = frame(k.at(s));
    const double dx = q.x - le.x, dy = q.y - le.y;
    return vec2{(dx * cx + dy * cy) / c2, (-dx * cy + dy * cx) / c2};
  };
  // A surface as (xi, eta) samples from the leading to the trailing edge,
  // fine enough that linear interpolation between them is far below the
  // thin-airfoil model's own accuracy.
  const int m = 1000;
  auto sample = [&](double s_from, double s_to) {
    std::vector<vec2> out(m + 1);
    for (int i = 0; i <= m; ++i) {
      const double f = 0.5 * (1.0 - std::cos(pi * i / m));
      out[i] = local(s_from + (s_to - s_from) * f);
    }
    return out;
  };
  const std::vector<vec2> up = sample(k.s_le, 0.0), lo = sample(k.s_le, k.s_end);
  // Where the ray p + t d, t > 0 (d a unit vector), meets the polyline (its
  // last segment extended, as for eta_at); the hit nearest p. Returns false
  // when it misses.
  auto hit = [](const std::vector<vec2>& poly, vec2 p, vec2 d, vec2& q) {
    double best = INFINITY;
    for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
      const vec2 a = poly[i], b = poly[i + 1];
      const double ex = b.x - a.x, ey = b.y - a.y;
      const double den = d.x * ey - d.y * ex;
      if (den == 0.0) continue;
      const double t = ((a.x - p.x) * ey - (a.y - p.y) * ex) / den;   // along d
      const double u = ((a.x - p.x) * d.y - (a.y - p.y) * d.x) / den;  // along the segment
      const bool last = i + 2 == poly.size();  // extended beyond the end (open trailing edge)
      if (u >= 0.0 && (u <= 1.0 || last) && t > 0.0 && t < best) {
        best = t;
        q = {p.x + t * d.x, p.y + t * d.y};
      }
    }
    return std::isfinite(best);
  };
  // The surface's eta at chordwise station x: the crossing nearest the
  // trailing edge; beyond the surface's last point (an open trailing edge
  // ends a little short of x = 1 on one side) its last segment is extended.
  auto eta_at = [](const std::vector<vec2>& poly, double x) {
    for (std::size_t i = poly.size() - 1; i-- > 0;) {
      const double x0 = poly[i].x, x1 = poly[i + 1].x;
      if ((x - x0) * (x - x1) <= 0.0 && x0 != x1) return poly[i].y + (poly[i + 1].y - poly[i].y) * (x - x0) / (x1 - x0);
    }
    const vec2 a = poly[poly.size() - 2], b = poly.back();
    return b.y + (b.y - a.y) * (x - b.x) / (b.x - a.x);
  };
  const int nm = 64;
  std::vector<vec2> mean(nm + 1);
  for (int j = 1; j <= nm; ++j) {
    const double x = cosine_fraction(j, nm);
    mean[j] = {x, j == nm ? 0.0 : 0.5 * (eta_at(up, x) + eta_at(lo, x))};
  }
  // The mean line's front end: where its extension through the first two
  // interior points meets the contour (for a NACA section, close to the nose
  // point x = 0, which is not the leading edge farthest from the trailing edge).
  auto front = [&]() {
    const double dx = mean[1].x - mean[2].x, dy = mean[1].y - mean[2].y, dl = std::hypot(dx, dy);
    vec2 qu, ql;
    const bool hu = hit(up, mean[1], {dx / dl, dy / dl}, qu), hl = hit(lo, mean[1], {dx / dl, dy / dl}, ql);
    if (hu && hl) return std::hypot(qu.x - mean[1].x, qu.y - mean[1].y) < std::hypot(ql.x - mean[1].x, ql.y - mean[1].y) ? qu : ql;
    return hu ? qu : hl ? ql : vec2{0.0, 0.0};
  };
  mean[0] = front();
  std::vector<vec2> corrected = mean;
  for (int j = 1; j < nm; ++j) {
    const double tx = mean[j + 1].x - mean[j - 1].x, ty = mean[j + 1].y - mean[j - 1].y, tl = std::hypot(tx, ty);
    const vec2 nrm{-ty / tl, tx / tl};
    vec2 qu, ql;
    if (!hit(up, mean[j], nrm, qu) || !hit(lo, mean[j], {-nrm.x, -nrm.y}, ql)) continue;
    const vec2 mid{0.5 * (qu.x + ql.x), 0.5 * (qu.y + ql.y)};
    corrected[j] = {mean[j].x, mid.y + (mean[j].x - mid.x) * ty / tx};
  }
  mean = corrected;
  mean[0] = front();
  // Thin-airfoil angle on the mean line's own chord (front end to trailing
  // edge), plus that chord's inclination in the frame.
  const double mx = mean[nm].x - mean[0].x, my = mean[nm].y - mean[0].y, ml2 = mx * mx + my * my;
  std::vector<double> xm, ym;
  for (const vec2& q : mean) {
    const double dx = q.x - mean[0].x, dy = q.y - mean[0].y;
    xm.push_back((dx * mx + dy * my) / ml2);
    ym.push_back((-dx * my + dy * mx) / ml2);
  }
  return thin_airfoil_zero_lift_angle(xm, ym) + std::atan2(cy, cx) + std::atan2(my, mx);
}

airfoil_nodes make_from_coordinates(const coordinates& c, int lower, int upper) {
  const coordinate_contour k = spline_coordinates(c);
  // The file's frame is kept: no rotation (the angle of attack is measured from
  // the file's x axis, as in XFOIL), lengths divided by the chord |te - le|,
  // and the trailing edge moved to (1, 0). A file already in chords with its
  // trailing edge at (1, 0) is used as it is.
  const double chord = std::hypot(k.te.x - k.le.x, k.te.y - k.le.y);
  if (!(chord > 1e-9)) throw std::invalid_argument("airfoil.points: degenerate (zero chord)");
  auto frame = [&](vec2 q) { return vec2{1.0 + (q.x - k.te.x) / chord, (q.y - k.te.y) / chord}; };
  // Selig order runs TE -> upper -> LE -> lower -> TE; the solver wants the
  // reverse (TE -> lower -> LE -> upper -> TE).
  const std::vector<double> s_low = surface_nodes(k, k.s_le, k.s_end, lower);
  const std::vector<double> s_up = surface_nodes(k, k.s_le, 0.0, upper);
  airfoil_nodes a;
  a.lower = lower;
  a.upper = upper;
  for (int j = lower; j >= 0; --j) a.nodes.push_back(frame(k.at(s_low[j])));
  for (int j = 1; j <= upper; ++j) a.nodes.push_back(frame(k.at(s_up[j])));
  a.nodes.front() = {1.0, 0.0};
  a.nodes.back() = {1.0, 0.0};
  // Orientation check: the upper surface (Selig's first half) must lie above.
  double area2 = 0.0;
  for (std::size_t i = 0; i + 1 < a.nodes.size(); ++i)
    area2 += a.nodes[i].x * a.nodes[i + 1].y - a.nodes[i + 1].x * a.nodes[i].y;
  if (area2 > 0.0)
    throw std::invalid_argument("airfoil.points: must be in Selig order (trailing edge, upper surface, leading edge, lower surface)");
  a.zero_lift_angle = coordinate_zero_lift_angle(k, frame);
  if (!std::isfinite(a.zero_lift_angle))
    throw std::invalid_argument("airfoil.points: no mean line between the two surfaces (not an airfoil in Selig order?)");
  return a;
}

}  // namespace

double naca4_thickness(const naca4& n, double x) {
  const double c5 = n.trailing_edge == naca_trailing_edge::closed_form ? -0.1036 : -0.1015;
  x = std::clamp(x, 0.0, 1.0);
  return n.thickness / 0.2 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x + c5 * x * x * x * x);
}

double naca4_camber(const naca4& n, double x) {
  const double m = n.camber, p = n.camber_position;
  if (m == 0.0) return 0.0;
  if (x <= p) return m / (p * p) * (2.0 * p * x - x * x);
  return m / ((1.0 - p) * (1.0 - p)) * (1.0 - 2.0 * p + 2.0 * p * x - x * x);
}

double naca4_camber_slope(const naca4& n, double x) {
  const double m = n.camber, p = n.camber_position;
  if (m == 0.0) return 0.0;
  if (x <= p) return 2.0 * m / (p * p) * (p - x);
  return 2.0 * m / ((1.0 - p) * (1.0 - p)) * (p - x);
}

double naca4_zero_lift_angle(const naca4& n) {
  // alpha_L0 = -(1/pi) int_0^pi y_c'(x(t)) (cos t - 1) dt with x = (1 - cos t)/2.
  // On each piece y_c' = K (p - x) = K (p - 1/2 + cos t / 2), whose product with
  // (cos t - 1) integrates to F(t) = (p - 1) sin t - (p - 3/4) t + sin(2t)/8.
  const double m = n.camber, p = n.camber_position;
  if (m == 0.0) return 0.0;
  auto F = [p](double t) { return (p - 1.0) * std::sin(t) - (p - 0.75) * t + std::sin(2.0 * t) / 8.0; };
  const double tp = std::acos(1.0 - 2.0 * p);
  const double k1 = 2.0 * m / (p * p), k2 = 2.0 * m / ((1.0 - p) * (1.0 - p));
  return -(k1 * (F(tp) - F(0.0)) + k2 * (F(pi) - F(tp))) / pi;
}

double thin_airfoil_zero_lift_angle(const std::vector<double>& x, const std::vector<double>& yc) {
  // The mean line is taken piecewise linear between the samples, so its slope
  // is constant on each interval and (cos t - 1) integrates exactly there.
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double dx = x[i + 1] - x[i];
    if (dx <= 0.0) continue;
    const double slope = (yc[i + 1] - yc[i]) / dx;
    const double t0 = std::acos(std::clamp(1.0 - 2.0 * x[i], -1.0, 1.0));
    const double t1 = std::acos(std::clamp(1.0 - 2.0 * x[i + 1], -1.0, 1.0));
    // exact integral of (cos t - 1) over [t0, t1] times the constant slope
    sum += slope * ((std::sin(t1) - std::sin(t0)) - (t1 - t0));
  }
  return -sum / pi;
}

vec2 joukowski_map::point(double theta) const {
  const double zx = xz + a * std::cos(theta), zy = yz + a * std::sin(theta);
  const double r2 = zx * zx + zy * zy;
  const double X = zx + c * c * zx / r2, Y = zy - c * c * zy / r2;
  return {(X - x_min) / chord, Y / chord};
}

joukowski_map make_joukowski_map(const joukowski& j) {
  joukowski_map m{};
  m.xz = j.center.x;
  m.yz = j.center.y;
  m.a = j.radius;
  if (!(m.a > 0.0) || !(m.a > std::abs(m.yz)))
    throw std::invalid_argument("airfoil.radius: must exceed |center y|");
  m.c = m.xz + std::sqrt(m.a * m.a - m.yz * m.yz);
  if (!(m.c > 1e-9)) throw std::invalid_argument("airfoil.center: the circle must enclose the origin with zeta = c > 0 on it");
  if (std::hypot(m.xz, m.yz) >= m.a) throw std::invalid_argument("airfoil.center: must lie inside the circle (|center| < radius)");
  m.theta_te = std::atan2(-m.yz, m.c - m.xz);  // = -beta
  m.x_min = 0.0;
  m.chord = 1.0;
  // z-plane x at circle angle t (before normalisation).
  auto zx_of = [&](double t) {
    const double zx = m.xz + m.a * std::cos(t), zy = m.yz + m.a * std::sin(t);
    return zx + m.c * m.c * zx / (zx * zx + zy * zy);
  };
  m.theta_le = golden_min(zx_of, m.theta_te + 0.5 * pi, m.theta_te + 1.5 * pi);
  m.x_min = zx_of(m.theta_le);
  m.chord = 2.0 * m.c - m.x_min;
  return m;
}

// ---------------------------------------------------------------- NACA 5-digit
//
// The mean lines of the NACA 5-digit sections, for a design lift coefficient
// of 0.3 (L = 2), scaled in proportion to the design lift otherwise:
//   standard (Q = 0):  y_c = k1/6 (x^3 - 3 m x^2 + m^2 (3 - m) x)     x < m
//                      y_c = k1 m^3/6 (1 - x)                          x >= m
//   reflexed (Q = 1):  y_c = k1/6 ((x - m)^3 - r (1 - m)^3 x - m^3 x + m^3)      x < m
//                      y_c = k1/6 (r (x - m)^3 - r (1 - m)^3 x - m^3 x + m^3)    x >= m
// with r = k2/k1. The constants m, k1 (and k2/k1) are the tabulated ones of
// Abbott & von Doenhoff, "Theory of Wing Sections" (Dover 1959), sec. 6.6 and
// the tables of the 5-digit mean lines in appendix II (the same values XFOIL's
// NACA command uses; tests/solver/test_geometry.cpp checks our ordinates
// against XFOIL 6.99's NACA 23012, 23015 and 23112 files).
namespace {

struct naca5_row {
  double m, k1, k2_over_k1;
};
// Index P - 1, P = 1..5 (maximum camber near x = 0.05, ..., 0.25).
constexpr naca5_row naca5_standard[5] = {
    {0.0580, 361.400, 0.0}, {0.1260, 51.640, 0.0}, {0.2025, 15.957, 0.0}, {0.2900, 6.643, 0.0}, {0.3910, 3.230, 0.0}};
// P = 2..5 ("221" to "251"); the tables give no reflexed line for P = 1.
constexpr naca5_row naca5_reflexed[4] = {
    {0.1300, 51.990, 0.000764}, {0.2170, 15.793, 0.00677}, {0.3180, 6.520, 0.0303}, {0.4410, 3.191, 0.1355}};

naca4 naca5_thickness_form(const naca5& n) {
  naca4 t;
  t.thickness = n.thickness;
  t.trailing_edge = n.trailing_edge;
  return t;
}

naca5_constants checked_naca5(const naca5& n) {
  naca5_constants k;
  if (std::string e = naca5_mean_line(n, k); !e.empty()) throw std::invalid_argument("airfoil.code: " + e);
  return k;
}

airfoil_nodes make_naca5(const naca5& n, int lower, int upper) {
  if (!(n.thickness > 0.0 && n.thickness <= 0.5)) throw std::invalid_argument("airfoil.thickness: must be in (0, 0.5]");
  checked_naca5(n);
  const naca4 t = naca5_thickness_form(n);
  // As make_naca4: standard_closed closes the published open trailing edge
  // with the linear ramp x * y_t(1).
  const double te_half_thickness = n.trailing_edge == naca_trailing_edge::standard_closed ? naca4_thickness(t, 1.0) : 0.0;
  auto surface_point = [&](double x, bool up) {
    const double yt = naca4_thickness(t, x) - te_half_thickness * x, yc = naca5_camber(n, x);
    const double d = std::atan(naca5_camber_slope(n, x));
    return up ? vec2{x - yt * std::sin(d), yc + yt * std::cos(d)} : vec2{x + yt * std::sin(d), yc - yt * std::cos(d)};
  };
  airfoil_nodes a;
  a.lower = lower;
  a.upper = upper;
  for (int k = 0; k <= lower; ++k) a.nodes.push_back(surface_point(1.0 - cosine_fraction(k, lower), false));
  for (int k = 1; k <= upper; ++k) a.nodes.push_back(surface_point(cosine_fraction(k, upper), true));
  // The mean line ends at (0, 0) and (1, 0) (y_c(1) = 0 for both lines).
  a.nodes.front() = {1.0, 0.0};
  a.nodes.back() = {1.0, 0.0};
  a.nodes[lower] = {0.0, 0.0};
  a.zero_lift_angle = naca5_zero_lift_angle(n);
  return a;
}

}  // namespace

std::string naca5_mean_line(const naca5& n, naca5_constants& out) {
  if (n.design_lift < 1 || n.design_lift > 9)
    return "the first digit (design lift coefficient 0.15 L) must be 1 to 9";
  if (!n.reflexed) {
    if (n.camber_position < 1 || n.camber_position > 5)
      return "the second digit (camber position) must be 1 to 5 for the standard mean line (210 to 250)";
    const naca5_row& r = naca5_standard[n.camber_position - 1];
    out = {r.m, r.k1, 0.0};
    return {};
  }
  if (n.camber_position < 2 || n.camber_position > 5)
    return "the second digit (camber position) must be 2 to 5 for the reflexed mean line (221 to 251)";
  const naca5_row& r = naca5_reflexed[n.camber_position - 2];
  out = {r.m, r.k1, r.k2_over_k1};
  return {};
}

double naca5_camber(const naca5& n, double x) {
  const naca5_constants k = checked_naca5(n);
  const double m = k.m, r = k.k2_over_k1, scale = n.design_lift / 2.0;
  x = std::clamp(x, 0.0, 1.0);
  if (!n.reflexed) {
    if (x < m) return scale * k.k1 / 6.0 * (x * x * x - 3.0 * m * x * x + m * m * (3.0 - m) * x);
    return scale * k.k1 * m * m * m / 6.0 * (1.0 - x);
  }
  const double d = x - m, tail = r * (1.0 - m) * (1.0 - m) * (1.0 - m) * x + m * m * m * x - m * m * m;
  if (x < m) return scale * k.k1 / 6.0 * (d * d * d - tail);
  return scale * k.k1 / 6.0 * (r * d * d * d - tail);
}

double naca5_camber_slope(const naca5& n, double x) {
  const naca5_constants k = checked_naca5(n);
  const double m = k.m, r = k.k2_over_k1, scale = n.design_lift / 2.0;
  x = std::clamp(x, 0.0, 1.0);
  if (!n.reflexed) {
    if (x < m) return scale * k.k1 / 6.0 * (3.0 * x * x - 6.0 * m * x + m * m * (3.0 - m));
    return -scale * k.k1 * m * m * m / 6.0;
  }
  const double d = x - m, tail = r * (1.0 - m) * (1.0 - m) * (1.0 - m) + m * m * m;
  if (x < m) return scale * k.k1 / 6.0 * (3.0 * d * d - tail);
  return scale * k.k1 / 6.0 * (3.0 * r * d * d - tail);
}

double naca5_zero_lift_angle(const naca5& n) {
  // alpha_L0 = -(1/pi) int_0^pi y_c'(x(t)) (cos t - 1) dt, x = (1 - cos t)/2,
  // by Simpson's rule on each side of t(m), where y_c'' jumps (the slope is
  // continuous and smooth on each side: the rule converges at fourth order;
  // 2 x 2000 intervals leave less than 1e-12 rad).
  const double m = checked_naca5(n).m, tm = std::acos(1.0 - 2.0 * m);
  auto f = [&](double t) { return naca5_camber_slope(n, 0.5 * (1.0 - std::cos(t))) * (std::cos(t) - 1.0); };
  auto simpson = [&](double a, double b) {
    const int k = 2000;
    const double h = (b - a) / k;
    double sum = f(a) + f(b);
    for (int i = 1; i < k; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
    return sum * h / 3.0;
  };
  return -(simpson(0.0, tm) + simpson(tm, pi)) / pi;
}

double naca5_thickness(const naca5& n, double x) { return naca4_thickness(naca5_thickness_form(n), x); }

airfoil_nodes make_airfoil(const airfoil& shape, int lower, int upper) {
  if (lower < 2 || upper < 2) throw std::invalid_argument("panels: need at least 2 panels on each surface");
  if (const auto* n = std::get_if<naca4>(&shape)) return make_naca4(*n, lower, upper);
  if (const auto* n = std::get_if<naca5>(&shape)) return make_naca5(*n, lower, upper);
  if (const auto* j = std::get_if<joukowski>(&shape)) return make_joukowski(*j, lower, upper);
  return make_from_coordinates(std::get<coordinates>(shape), lower, upper);
}

namespace {
bool segments_cross(vec2 a, vec2 b, vec2 c, vec2 d) {
  auto orient = [](vec2 p, vec2 q, vec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}
}  // namespace

panel_geometry make_panels(const airfoil_nodes& a, double control_point) {
  panel_geometry g;
  g.nodes = a.nodes;
  g.lower = a.lower;
  g.upper = a.upper;
  g.control_point = control_point;
  const int n = a.lower + a.upper;
  if (static_cast<int>(a.nodes.size()) != n + 1) throw std::invalid_argument("panels: node count mismatch");
  for (int j = 0; j < n; ++j) {
    const vec2 p = a.nodes[j], q = a.nodes[j + 1];
    const double dx = q.x - p.x, dy = q.y - p.y, l = std::hypot(dx, dy);
    if (!(l > 1e-12)) throw std::invalid_argument("panels: zero-length panel (too many panels for this shape)");
    g.theta.push_back(std::atan2(dy, dx));
    g.length.push_back(l);
    g.cos_t.push_back(dx / l);
    g.sin_t.push_back(dy / l);
    const double off = (j >= a.lower ? control_point : 1.0 - control_point) * l;
    g.collocation_offset.push_back(off);
    g.collocation.push_back({p.x + off * dx / l, p.y + off * dy / l});
    g.cp_offset.push_back(0.5 * l);
    g.control.push_back({0.5 * (p.x + q.x), 0.5 * (p.y + q.y)});
  }
  // A self-crossing contour (e.g. a trailing-edge crossing) is bad geometry.
  for (int i = 0; i < n; ++i)
    for (int j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (segments_cross(g.nodes[i], g.nodes[i + 1], g.nodes[j], g.nodes[j + 1]))
        throw std::invalid_argument("airfoil: the paneled contour crosses itself");
    }
  return g;
}

bool inside_contour(const std::vector<vec2>& nodes, vec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = nodes.size() - 1; i < nodes.size(); j = i++) {
    const vec2 a = nodes[i], b = nodes[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double distance_to_contour(const std::vector<vec2>& nodes, vec2 p) {
  double best = INFINITY;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const vec2 a = nodes[i], b = nodes[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy));
  }
  return best;
}

}  // namespace shearfoil::solver
