// Onset stage: headwinds (UNISFL, EXPSFL) and drafts (DBLFL, DBLNS, DBLCS,
// DBLSN) rotated by the angle of attack (ROTATE).
#include "shearfoil/solver/onset.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shearfoil::solver {

onset_field::onset_field(const headwind& h, const std::optional<draft>& d, double alpha_rad, double domain_size)
    : head_(h), draft_(d), ca_(std::cos(alpha_rad)), sa_(std::sin(alpha_rad)), size_(domain_size) {}

double onset_field::headwind_speed(double n) const {
  if (const auto* u = std::get_if<uniform_flow>(&head_)) return u->speed;
  if (const auto* l = std::get_if<linear_shear>(&head_)) return l->speed + l->shear * n;
  const auto& g = std::get<gaussian_jet>(head_);
  const double r = n / g.width;
  return g.speed * (1.0 + g.amplitude * std::exp(-r * r));
}

double onset_field::headwind_shear(double n) const {
  if (std::holds_alternative<uniform_flow>(head_)) return 0.0;
  if (const auto* l = std::get_if<linear_shear>(&head_)) return l->shear;
  const auto& g = std::get<gaussian_jet>(head_);
  const double r = n / g.width;
  return -2.0 * g.speed * g.amplitude * r / g.width * std::exp(-r * r);
}

double onset_field::draft_speed(double s) const {
  if (!draft_) return 0.0;
  const draft& d = *draft_;
  constexpr double pi = std::numbers::pi;
  switch (d.shape) {
    case draft_shape::uniform: return d.speed;
    case draft_shape::linear: return d.speed + d.shear * s;
    case draft_shape::gaussian: {
      const double r = s / d.width;
      return d.speed * (1.0 + d.amplitude * std::exp(-r * r));
    }
    case draft_shape::cosine: return d.speed * (1.0 - std::cos((s + 0.5 * size_) * pi / 20.0));
    case draft_shape::sine: return d.speed * (1.0 - std::sin((s + 0.5 * size_) * pi / 20.0));
  }
  return 0.0;
}

double onset_field::draft_slope(double s) const {
  if (!draft_) return 0.0;
  const draft& d = *draft_;
  constexpr double pi = std::numbers::pi;
  switch (d.shape) {
    case draft_shape::uniform: return 0.0;
    case draft_shape::linear: return d.shear;
    case draft_shape::gaussian: {
      const double r = s / d.width;
      return -2.0 * d.speed * d.amplitude * r / d.width * std::exp(-r * r);
    }
    case draft_shape::cosine: return d.speed * std::sin((s + 0.5 * size_) * pi / 20.0) * pi / 20.0;
    case draft_shape::sine: return -d.speed * std::cos((s + 0.5 * size_) * pi / 20.0) * pi / 20.0;
  }
  return 0.0;
}

double onset_field::headwind_integral(double n) const {
  if (const auto* u = std::get_if<uniform_flow>(&head_)) return u->speed * n;
  if (const auto* l = std::get_if<linear_shear>(&head_)) return l->speed * n + 0.5 * l->shear * n * n;
  const auto& g = std::get<gaussian_jet>(head_);
  return g.speed * (n + g.amplitude * g.width * 0.5 * std::sqrt(std::numbers::pi) * std::erf(n / g.width));
}

double onset_field::draft_integral(double s) const {
  if (!draft_) return 0.0;
  const draft& d = *draft_;
  constexpr double pi = std::numbers::pi;
  const double k = pi / 20.0, s0 = 0.5 * size_;
  switch (d.shape) {
    case draft_shape::uniform: return d.speed * s;
    case draft_shape::linear: return d.speed * s + 0.5 * d.shear * s * s;
    case draft_shape::gaussian: return d.speed * (s + d.amplitude * d.width * 0.5 * std::sqrt(pi) * std::erf(s / d.width));
    case draft_shape::cosine: return d.speed * (s - (std::sin((s + s0) * k) - std::sin(s0 * k)) / k);
    case draft_shape::sine: return d.speed * (s + (std::cos((s + s0) * k) - std::cos(s0 * k)) / k);
  }
  return 0.0;
}

double onset_field::stream_function(vec2 p) const {
  // In the wind frame V_s = d psi/dn and V_n = -d psi/ds.
  const double s = p.x * ca_ + p.y * sa_, n = -p.x * sa_ + p.y * ca_;
  const double sign = draft_ && draft_->downward ? -1.0 : 1.0;
  return headwind_integral(n) - sign * draft_integral(s);
}

vec2 onset_field::velocity(vec2 p) const {
  const double s = p.x * ca_ + p.y * sa_, n = -p.x * sa_ + p.y * ca_;
  const double U = headwind_speed(n);
  const double W = (draft_ && draft_->downward ? -1.0 : 1.0) * draft_speed(s);
  // U e_s + W e_n with e_s = (ca, sa), e_n = (-sa, ca)
  return {U * ca_ - W * sa_, U * sa_ + W * ca_};
}

double onset_field::vorticity(vec2 p) const {
  const double s = p.x * ca_ + p.y * sa_, n = -p.x * sa_ + p.y * ca_;
  const double dW = (draft_ && draft_->downward ? -1.0 : 1.0) * draft_slope(s);
  // zeta is frame invariant: dV_n/ds - dV_s/dn.
  return dW - headwind_shear(n);
}

bool onset_field::constant_vorticity() const {
  if (std::holds_alternative<gaussian_jet>(head_)) {
    const auto& g = std::get<gaussian_jet>(head_);
    if (g.amplitude != 0.0) return false;
  }
  if (draft_) {
    switch (draft_->shape) {
      case draft_shape::uniform:
      case draft_shape::linear: break;
      case draft_shape::gaussian: if (draft_->amplitude != 0.0) return false; break;
      default: if (draft_->speed != 0.0) return false; break;
    }
  }
  return true;
}

double onset_field::vorticity_band() const {
  if (const auto* g = std::get_if<gaussian_jet>(&head_)) return g->amplitude == 0.0 ? 0.0 : 6.5 * g->width;  // e^{-42} < 1e-18
  if (const auto* l = std::get_if<linear_shear>(&head_)) return l->shear == 0.0 ? 0.0 : HUGE_VAL;
  return 0.0;
}

double onset_field::speed_scale() const {
  return std::visit([](const auto& h) { return h.speed; }, head_);
}

}  // namespace shearfoil::solver

// ---------------------------------------------------------------- sampled

namespace shearfoil::solver {

sampled_onset::sampled_onset(std::function<vec2(vec2)> velocity, const domain& square, int refine)
    : v_(std::move(velocity)) {
  // The lattice has one ghost node beyond each side of the square, so the
  // bicubic stencil is centred up to the boundary: M = m + 2 nodes per side,
  // node (I, J) at (x_l + (I - 1) h, y_b + (J - 1) h).
  const int m = std::max(1, refine) * (square.grid - 1) + 1;
  h_ = square.size / (m - 1);
  m_ = m + 2;
  x0_ = square.center.x - 0.5 * square.size - h_;
  y0_ = square.center.y - 0.5 * square.size - h_;
  const int M = m_;
  const double xl = x0_ + h_;
  psi_.assign(static_cast<std::size_t>(M) * M, 0.0);
  auto at = [&](int I, int J) -> double& { return psi_[static_cast<std::size_t>(J) * M + I]; };
  // Simpson's rule on one lattice interval from a to b (a, b one step apart).
  auto simpson = [&](vec2 a, vec2 b, bool along_y) {
    const vec2 mid{0.5 * (a.x + b.x), 0.5 * (a.y + b.y)};
    const vec2 fa = v_(a), fm = v_(mid), fb = v_(b);
    return along_y ? h_ * (fa.x + 4.0 * fm.x + fb.x) / 6.0 : h_ * (fa.y + 4.0 * fm.y + fb.y) / 6.0;
  };
  // Up the inflow (left) edge: psi = int u dy.
  for (int J = 1; J < M; ++J) {
    const double y = y0_ + J * h_;
    at(1, J) = at(1, J - 1) + simpson({xl, y - h_}, {xl, y}, true);
  }
  // Along each row from the left edge: psi -= int v dx (and back one node
  // to the ghost column).
  for (int J = 0; J < M; ++J) {
    const double y = y0_ + J * h_;
    for (int I = 2; I < M; ++I) {
      const double x = x0_ + I * h_;
      at(I, J) = at(I - 1, J) - simpson({x - h_, y}, {x, y}, false);
    }
    at(0, J) = at(1, J) + simpson({x0_, y}, {xl, y}, false);
  }
  psi_le_ = lattice_psi(0.0, 0.0);
  const vec2 le = v_({0.0, 0.0});
  const double s = std::hypot(le.x, le.y);
  scale_ = std::isfinite(s) && s > 0.0 ? s : 1.0;
}

double sampled_onset::lattice_psi(double x, double y) const {
  const int M = m_;
  // Clamped onto the square (lattice nodes 1 .. M - 2).
  const double fx = std::clamp((x - x0_) / h_, 1.0, double(M - 2));
  const double fy = std::clamp((y - y0_) / h_, 1.0, double(M - 2));
  const int i = std::min(static_cast<int>(fx), M - 3), j = std::min(static_cast<int>(fy), M - 3);
  const double tx = fx - i, ty = fy - j;
  // Catmull-Rom weights over nodes i - 1 .. i + 2 (all on the lattice).
  auto weights = [](double t, double w[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
    w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
  };
  double wx[4], wy[4];
  weights(tx, wx);
  weights(ty, wy);
  double sum = 0.0;
  for (int b = 0; b < 4; ++b) {
    const std::size_t row = static_cast<std::size_t>(j - 1 + b) * M;
    double r = 0.0;
    for (int a = 0; a < 4; ++a) r += wx[a] * psi_[row + static_cast<std::size_t>(i - 1 + a)];
    sum += wy[b] * r;
  }
  return sum;
}

double sampled_onset::stream_function(vec2 p) const { return lattice_psi(p.x, p.y) - psi_le_; }

// ---------------------------------------------------------------- inflow

std::vector<boundary_node> inflow_boundary(const onset_model& onset, const domain& square, int n) {
  const double h = square.size / (n - 1);
  const double x0 = square.center.x - 0.5 * square.size, y0 = square.center.y - 0.5 * square.size;
  struct walked {
    boundary_node at;
    vec2 inward;
  };
  std::vector<walked> walk;
  for (int i = n - 1; i >= 1; --i) walk.push_back({{i, 0}, {0.0, 1.0}});
  for (int j = 0; j < n; ++j) walk.push_back({{0, j}, {1.0, 0.0}});
  for (int i = 1; i < n; ++i) walk.push_back({{i, n - 1}, {0.0, -1.0}});
  std::vector<unsigned char> in(walk.size());
  for (std::size_t k = 0; k < walk.size(); ++k) {
    const vec2 p{x0 + walk[k].at.i * h, y0 + walk[k].at.j * h};
    const vec2 v = onset.velocity(p);
    const double flux = v.x * walk[k].inward.x + v.y * walk[k].inward.y;
    in[k] = flux > 1e-9 * std::hypot(v.x, v.y);
  }
  // The left-edge node nearest the leading edge's height.
  const int jle = std::clamp(static_cast<int>(std::lround((0.0 - y0) / h)), 0, n - 1);
  const std::size_t seed = static_cast<std::size_t>(n - 1 + jle);
  std::vector<boundary_node> out;
  if (!in[seed]) return out;
  std::size_t a = seed, b = seed;
  while (a > 0 && in[a - 1]) --a;
  while (b + 1 < walk.size() && in[b + 1]) ++b;
  for (std::size_t k = a; k <= b; ++k) out.push_back(walk[k].at);
  return out;
}

}  // namespace shearfoil::solver
