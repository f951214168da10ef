// Wind fields: gridded corridors (bilinear and the seed's four-corner rule,
// eq. 4.7) and the Oseguera-Bowles microburst with its slice through the axis.
#include "shearfoil/solver/wind_field.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shearfoil::solver {

double to_metres(length_unit u) { return u == length_unit::ft ? metres_per_foot : 1.0; }

double to_metres_per_second(speed_unit u) {
  switch (u) {
    case speed_unit::m_per_s: return 1.0;
    case speed_unit::ft_per_s: return metres_per_foot;
    case speed_unit::knot: return metres_per_second_per_knot;
  }
  return 1.0;
}

// ---------------------------------------------------------------- gridded

std::string gridded_wind::validate() const {
  if (nx < 2 || nz < 2) return "wind_field.size: need at least 2 x 2 nodes";
  if (nx > 100000 || nz > 100000) return "wind_field.size: at most 100000 nodes per side";
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(nz);
  if (u.size() != n) return "wind_field.u: must have nx * nz values";
  if (w.size() != n) return "wind_field.w: must have nx * nz values";
  if (!(std::isfinite(x0) && std::isfinite(z0))) return "wind_field.origin: must be finite";
  if (!(std::isfinite(dx) && dx > 0.0)) return "wind_field.dx: must be > 0";
  if (!(std::isfinite(dz) && dz > 0.0)) return "wind_field.dz: must be > 0";
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(u[k])) {
      std::ostringstream os;
      os << "wind_field.u: value " << k << " is not finite";
      return os.str();
    }
    if (!std::isfinite(w[k])) {
      std::ostringstream os;
      os << "wind_field.w: value " << k << " is not finite";
      return os.str();
    }
  }
  return {};
}

namespace {

// Cell index and fractional position along one axis, clamped to the grid.
struct axis_pos {
  int i;
  double t;
  bool clamped;
};

axis_pos locate(double x, double x0, double dx, int n) {
  const double s = (x - x0) / dx;
  axis_pos p{0, 0.0, false};
  if (!(s > 0.0)) {  // also catches NaN
    p.clamped = s < 0.0 || std::isnan(s);
    return p;
  }
  if (s >= n - 1) {
    p.i = n - 2;
    p.t = 1.0;
    p.clamped = s > n - 1;
    return p;
  }
  p.i = std::min(static_cast<int>(s), n - 2);
  p.t = s - p.i;
  return p;
}

}  // namespace

earth_wind gridded_wind::at(double x, double z) const {
  const axis_pos a = locate(x, x0, dx, nx), b = locate(z, z0, dz, nz);
  const std::size_t k00 = static_cast<std::size_t>(b.i) * nx + a.i, k10 = k00 + 1, k01 = k00 + nx, k11 = k01 + 1;
  const double c00 = (1 - a.t) * (1 - b.t), c10 = a.t * (1 - b.t), c01 = (1 - a.t) * b.t, c11 = a.t * b.t;
  return {c00 * u[k00] + c10 * u[k10] + c01 * u[k01] + c11 * u[k11],
          c00 * w[k00] + c10 * w[k10] + c01 * w[k01] + c11 * w[k11]};
}

std::array<double, 4> gridded_wind::gradient(double x, double z) const {
  const axis_pos a = locate(x, x0, dx, nx), b = locate(z, z0, dz, nz);
  const std::size_t k00 = static_cast<std::size_t>(b.i) * nx + a.i, k10 = k00 + 1, k01 = k00 + nx, k11 = k01 + 1;
  auto ddx = [&](const std::vector<double>& f) {
    return a.clamped ? 0.0 : ((1 - b.t) * (f[k10] - f[k00]) + b.t * (f[k11] - f[k01])) / dx;
  };
  auto ddz = [&](const std::vector<double>& f) {
    return b.clamped ? 0.0 : ((1 - a.t) * (f[k01] - f[k00]) + a.t * (f[k11] - f[k10])) / dz;
  };
  return {ddx(u), ddz(u), ddx(w), ddz(w)};
}

void gridded_wind::convert_to_si(length_unit length, speed_unit speed) {
  const double l = to_metres(length), s = to_metres_per_second(speed);
  x0 *= l;
  z0 *= l;
  dx *= l;
  dz *= l;
  for (double& v : u) v *= s;
  for (double& v : w) v *= s;
}

earth_wind four_corner(const corner_winds& c, double xl, double xr, double zl, double zu, double x, double z) {
  x = std::clamp(x, std::min(xl, xr), std::max(xl, xr));
  z = std::clamp(z, std::min(zl, zu), std::max(zl, zu));
  // SUBAREA: distances to the four edges, then the four sub-areas, each the
  // one diagonally opposite its corner.
  const double to_left = std::abs(x - xl), to_right = std::abs(xr - x);
  const double to_bottom = std::abs(z - zl), to_top = std::abs(zu - z);
  const std::array<double, 4> area{to_right * to_top,    // corner 1, lower left
                                   to_left * to_top,     // corner 2, lower right
                                   to_left * to_bottom,  // corner 3, upper right
                                   to_right * to_bottom};  // corner 4, upper left
  // WINTPL
  double su = 0.0, sw = 0.0, sa = 0.0;
  for (int i = 0; i < 4; ++i) {
    su += c.w[i].u * area[i];
    sw += c.w[i].w * area[i];
    sa += area[i];
  }
  if (!(sa > 0.0)) return c.w[0];  // degenerate rectangle
  return {su / sa, sw / sa};
}

// ---------------------------------------------------------------- microburst

namespace {

// (1 - exp(-x^2)) / x, finite and accurate at x -> 0 (-> x).
double outflow_shape(double x) {
  if (x == 0.0) return 0.0;
  return -std::expm1(-x * x) / x;
}

// d/dx of outflow_shape: 2 exp(-x^2) - (1 - exp(-x^2)) / x^2, -> 1 at x = 0.
double outflow_shape_dx(double x) {
  const double x2 = x * x;
  if (x2 < 1e-6) return 1.0 - 1.5 * x2;  // series: 1 - 3x^2/2 + ...
  return 2.0 * std::exp(-x2) + std::expm1(-x2) / x2;
}

}  // namespace

std::string microburst::validate() const {
  if (!(std::isfinite(lambda) && lambda >= 0.0)) return "microburst.lambda: must be finite and >= 0";
  if (!(std::isfinite(radius) && radius > 0.0)) return "microburst.radius: must be > 0";
  if (!(std::isfinite(z_star) && z_star > 0.0)) return "microburst.z_star: must be > 0";
  if (!(std::isfinite(epsilon) && epsilon > 0.0)) return "microburst.epsilon: must be > 0";
  if (!std::isfinite(x_center)) return "microburst.x_center: must be finite";
  return {};
}

double microburst::radial(double r, double z) const {
  const double h = std::exp(-z / z_star) - std::exp(-z / epsilon);
  return 0.5 * lambda * radius * outflow_shape(r / radius) * h;
}

double microburst::vertical(double r, double z) const {
  const double q = r / radius;
  const double g = epsilon * std::expm1(-z / epsilon) - z_star * std::expm1(-z / z_star);
  return -lambda * std::exp(-q * q) * g;
}

double microburst::radial_dr(double r, double z) const {
  const double h = std::exp(-z / z_star) - std::exp(-z / epsilon);
  return 0.5 * lambda * outflow_shape_dx(r / radius) * h;
}

double microburst::radial_dz(double r, double z) const {
  const double dh = -std::exp(-z / z_star) / z_star + std::exp(-z / epsilon) / epsilon;
  return 0.5 * lambda * radius * outflow_shape(r / radius) * dh;
}

double microburst::vertical_dr(double r, double z) const {
  const double q = r / radius;
  const double g = epsilon * std::expm1(-z / epsilon) - z_star * std::expm1(-z / z_star);
  return 2.0 * lambda * q / radius * std::exp(-q * q) * g;
}

earth_wind microburst::at(double x, double z) const {
  const double d = x - x_center, r = std::abs(d);
  const double s = d < 0.0 ? -1.0 : 1.0;
  return {s * radial(r, z), vertical(r, z)};
}

double microburst::slice_vorticity(double x, double z) const {
  const double d = x - x_center, r = std::abs(d);
  const double s = d < 0.0 ? -1.0 : 1.0;
  return s * (vertical_dr(r, z) - radial_dz(r, z));
}

double microburst::slice_divergence(double x, double z) const {
  const double r = std::abs(x - x_center);
  if (r == 0.0) return -radial_dr(0.0, z);  // limit of -u/r on the axis
  return -radial(r, z) / r;
}

double microburst_peak_radius_ratio() {
  // f(x) = (1 + 2x^2) exp(-x^2) - 1: positive below the root, negative above.
  double lo = 0.5, hi = 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double f = (1.0 + 2.0 * mid * mid) * std::exp(-mid * mid) - 1.0;
    if (f > 0.0) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

double microburst_peak_factor() { return 0.5 * outflow_shape(microburst_peak_radius_ratio()); }

double microburst_peak_altitude(double z_star, double epsilon) {
  return std::log(z_star / epsilon) * z_star * epsilon / (z_star - epsilon);
}

microburst make_microburst(const microburst_targets& t) {
  if (!(std::isfinite(t.radius) && t.radius > 0.0)) throw std::invalid_argument("microburst.radius: must be > 0");
  if (!(std::isfinite(t.max_outflow) && t.max_outflow > 0.0))
    throw std::invalid_argument("microburst.max_outflow: must be > 0");
  if (!(std::isfinite(t.outflow_depth) && t.outflow_depth > 0.0))
    throw std::invalid_argument("microburst.outflow_depth: must be > 0");
  if (!(std::isfinite(t.max_outflow_altitude) && t.max_outflow_altitude > 0.0 &&
        t.max_outflow_altitude < t.outflow_depth))
    throw std::invalid_argument("microburst.max_outflow_altitude: must satisfy 0 < z_m < outflow_depth");
  if (!std::isfinite(t.x_center)) throw std::invalid_argument("microburst.x_center: must be finite");
  microburst m;
  m.radius = t.radius;
  m.z_star = t.outflow_depth;
  m.x_center = t.x_center;
  // z_m(eps) rises from 0 (eps -> 0) to z* (eps -> z*): bisect on eps / z*.
  double lo = 1e-12, hi = 1.0 - 1e-12;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (microburst_peak_altitude(m.z_star, mid * m.z_star) < t.max_outflow_altitude) lo = mid; else hi = mid;
  }
  m.epsilon = 0.5 * (lo + hi) * m.z_star;
  const double zm = t.max_outflow_altitude;
  const double h = std::exp(-zm / m.z_star) - std::exp(-zm / m.epsilon);
  m.lambda = t.max_outflow / (microburst_peak_factor() * m.radius * h);
  return m;
}

microburst default_microburst() { return make_microburst(microburst_targets{}); }

// ---------------------------------------------------------------- either

std::string validate(const wind_model& m) {
  return std::visit([](const auto& f) { return f.validate(); }, m);
}

earth_wind wind_at(const wind_model& m, double x, double z) {
  return std::visit([&](const auto& f) { return f.at(x, z); }, m);
}

double wind_vorticity(const wind_model& m, double x, double z) {
  if (const auto* b = std::get_if<microburst>(&m)) return b->slice_vorticity(x, z);
  const auto g = std::get<gridded_wind>(m).gradient(x, z);
  return g[2] - g[1];
}

}  // namespace shearfoil::solver
