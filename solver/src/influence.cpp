// Influence stage: closed-form panel integrals (eqs. 3.40, 3.43; COEF).
#include "shearfoil/solver/influence.hpp"

#include <cmath>
#include <numbers>

namespace shearfoil::solver {

vec2 source_velocity(const panel_geometry& g, int j, vec2 p) {
  const double c = g.cos_t[j], s = g.sin_t[j], l = g.length[j];
  const vec2 o = g.nodes[j];
  // Local coordinates of p on panel j (eq. 4.6).
  const double xl = c * (p.x - o.x) + s * (p.y - o.y);
  const double zl = -s * (p.x - o.x) + c * (p.y - o.y);
  const double r0 = xl * xl + zl * zl, r1 = (xl - l) * (xl - l) + zl * zl;
  // int (x - s, z) / ((x - s)^2 + z^2) ds over [0, l]:
  const double u_local = 0.5 * std::log(r0 / r1);
  const double w_local = std::atan2(zl * l, r0 - xl * l);  // = atan((l-x)/z) - atan(-x/z), branch-safe
  return {u_local * c - w_local * s, u_local * s + w_local * c};
}

influence_matrices control_point_influence(const panel_geometry& g) {
  const int n = g.size();
  influence_matrices m{Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, n)};
  for (int i = 0; i < n; ++i) {
    const vec2 ni = g.normal(i), ti = g.tangent(i), p = g.control[i];
    for (int j = 0; j < n; ++j) {
      if (i == j) {
        // Appendix B: I_ii^n = pi (limit from outside), I_ii^t = ln(x/(l-x)).
        const double x = g.cp_offset[i], l = g.length[i];
        m.In(i, i) = std::numbers::pi;
        m.It(i, i) = std::log(x / (l - x));
        continue;
      }
      const vec2 v = source_velocity(g, j, p);
      m.In(i, j) = v.x * ni.x + v.y * ni.y;
      m.It(i, j) = v.x * ti.x + v.y * ti.y;
    }
  }
  return m;
}

Eigen::MatrixXd collocation_tangential_influence(const panel_geometry& g) {
  const int n = g.size();
  Eigen::MatrixXd It(n, n);
  for (int i = 0; i < n; ++i) {
    const vec2 ti = g.tangent(i), p = g.collocation[i];
    for (int j = 0; j < n; ++j) {
      if (i == j) {
        const double x = g.collocation_offset[i], l = g.length[i];
        It(i, i) = std::log(x / (l - x));
        continue;
      }
      const vec2 v = source_velocity(g, j, p);
      It(i, j) = v.x * ti.x + v.y * ti.y;
    }
  }
  return It;
}

field_influence point_influence(const panel_geometry& g, const std::vector<vec2>& points) {
  const int n = g.size(), k = static_cast<int>(points.size());
  field_influence f{Eigen::MatrixXd(k, n), Eigen::MatrixXd(k, n)};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < k; ++i) {
      const vec2 v = source_velocity(g, j, points[i]);
      f.Su(i, j) = v.x;
      f.Sv(i, j) = v.y;
    }
  return f;
}

namespace {
constexpr double pi = std::numbers::pi;
double wrap(double a) {  // to (-pi, pi]
  a = std::remainder(a, 2.0 * pi);
  return a <= -pi ? a + 2.0 * pi : a;
}
// Angle with its branch cut along +x (downstream), in (0, 2 pi].
double downstream_cut_angle(double x, double y) { return std::atan2(-y, -x) + pi; }
}  // namespace

namespace {
// The panel stream functions with the reference angle of p - c given, so that
// callers evaluating many panels at one point compute it once. Shares the two
// logarithms and arctangents between the source and the vortex integrals.
panel_stream unit_stream_ref(const panel_geometry& g, int j, vec2 p, double ref) {
  const double cs = g.cos_t[j], sn = g.sin_t[j], l = g.length[j];
  const vec2 o = g.nodes[j];
  const double x = cs * (p.x - o.x) + sn * (p.y - o.y);
  const double z = -sn * (p.x - o.x) + cs * (p.y - o.y);
  const double w0 = x, w1 = x - l;
  const double r0 = w0 * w0 + z * z, r1 = w1 * w1 + z * z;
  const double ln0 = r0 > 0.0 ? std::log(r0) : 0.0, ln1 = r1 > 0.0 ? std::log(r1) : 0.0;
  const double a0 = std::atan2(z, w0), a1 = std::atan2(z, w1);
  // Source: int_0^l atan2(z, x - s) ds = G(x) - G(x - l), G(w) = w atan2(z, w) + z/2 ln(w^2 + z^2).
  const double G = (w0 * a0 + 0.5 * z * ln0) - (w1 * a1 + 0.5 * z * ln1);
  // Vortex: int_0^l ln r ds = L(x) - L(x - l), L(w) = w/2 ln(w^2 + z^2) - w + z atan(w/z),
  // and z atan(w/z) = z (pi/2 sign z - atan2(z, w)) for z != 0.
  double L = 0.5 * (w0 * ln0 - w1 * ln1) - (w0 - w1);
  if (z != 0.0) L += z * ((a1 - a0));  // the pi/2 terms cancel in the difference
  panel_stream s;
  s.vortex = L;
  // Local angles are continuous along the panel; shift them so the angle at
  // mid-panel, measured from the direction of p - c, lies in (-pi, pi].
  // (Any angle between a0 and a1 lies on the same branch as the mid-panel
  // angle unless p is on the segment from the panel to c, inside the body.)
  const double mid_local = 0.5 * (a0 + a1);
  const double shift = wrap(mid_local + g.theta[j] - ref) - mid_local;
  s.source = G + l * shift;
  return s;
}
}  // namespace

panel_stream unit_stream(const panel_geometry& g, int j, vec2 p, vec2 c) {
  return unit_stream_ref(g, j, p, std::atan2(p.y - c.y, p.x - c.x));
}

vec2 interior_point(const panel_geometry& g) {
  // Mean of the two surfaces at mid-chord: nodes nearest x = 0.5 on each side.
  const int n = g.size();
  double yl = 0.0, yu = 0.0, bl = 1e9, bu = 1e9;
  for (int k = 1; k < n; ++k) {
    const double d = std::abs(g.nodes[k].x - 0.5);
    if (k < g.lower && d < bl) { bl = d; yl = g.nodes[k].y; }
    if (k > g.lower && d < bu) { bu = d; yu = g.nodes[k].y; }
  }
  return {0.5, 0.5 * (yl + yu)};
}

stream_influence point_stream_influence(const panel_geometry& g, const std::vector<vec2>& points) {
  const int n = g.size(), k = static_cast<int>(points.size());
  const vec2 c = interior_point(g);
  stream_influence f{Eigen::MatrixXd(k, n), Eigen::MatrixXd(k, n)};
  std::vector<double> ref(k);
  for (int i = 0; i < k; ++i) ref[i] = std::atan2(points[i].y - c.y, points[i].x - c.x);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < k; ++i) {
      const panel_stream s = unit_stream_ref(g, j, points[i], ref[i]);
      f.Ps(i, j) = s.source;
      f.Pv(i, j) = s.vortex;
    }
  return f;
}

double net_source_stream(const panel_geometry& g, const Eigen::VectorXd& sigma, vec2 p, vec2 c) {
  double q = 0.0;
  for (int j = 0; j < g.size(); ++j) q += sigma[j] * g.length[j];
  return q * downstream_cut_angle(p.x - c.x, p.y - c.y);
}

double panel_stream_function(const panel_geometry& g, const Eigen::VectorXd& sigma, const Eigen::VectorXd& gamma,
                             vec2 p) {
  const vec2 c = interior_point(g);
  double psi = net_source_stream(g, sigma, p, c);
  const double ref = std::atan2(p.y - c.y, p.x - c.x);
  for (int j = 0; j < g.size(); ++j) {
    const panel_stream s = unit_stream_ref(g, j, p, ref);
    psi += sigma[j] * s.source + gamma[j] * s.vortex;
  }
  return psi;
}

vec2 panel_velocity(const panel_geometry& g, const Eigen::VectorXd& sigma, const Eigen::VectorXd& gamma, vec2 p) {
  vec2 v{0.0, 0.0};
  for (int j = 0; j < g.size(); ++j) {
    const vec2 s = source_velocity(g, j, p);
    v.x += sigma[j] * s.x + gamma[j] * s.y;
    v.y += sigma[j] * s.y - gamma[j] * s.x;
  }
  return v;
}

}  // namespace shearfoil::solver
