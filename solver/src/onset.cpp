// Onset stage: headwinds (UNISFL, EXPSFL) and drafts (DBLFL, DBLNS, DBLCS,
// DBLSN) rotated by the angle of attack (ROTATE).
#include "shearfoil/solver/onset.hpp"

#include <cmath>
#include <numbers>

namespace shearfoil::solver {

onset_field::onset_field(const headwind& h, const std::optional<draft>& d, double alpha_rad, double domain_size)
    : head_(h), draft_(d), alpha_(alpha_rad), ca_(std::cos(alpha_rad)), sa_(std::sin(alpha_rad)), size_(domain_size) {}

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

bool onset_field::uniform() const {
  bool head_uniform = std::holds_alternative<uniform_flow>(head_) ||
                      (std::holds_alternative<linear_shear>(head_) && std::get<linear_shear>(head_).shear == 0.0) ||
                      (std::holds_alternative<gaussian_jet>(head_) && std::get<gaussian_jet>(head_).amplitude == 0.0);
  if (!head_uniform) return false;
  if (!draft_) return true;
  return draft_->shape == draft_shape::uniform || draft_->speed == 0.0 ||
         (draft_->shape == draft_shape::linear && draft_->shear == 0.0) ||
         (draft_->shape == draft_shape::gaussian && draft_->amplitude == 0.0);
}

double onset_field::speed_scale() const {
  return std::visit([](const auto& h) { return h.speed; }, head_);
}

}  // namespace shearfoil::solver
