#include "support/joukowski_exact.hpp"

#include <cmath>
#include <stdexcept>

namespace shearfoil::testing {

using detail::kPi;

double detail::reduceAbout(double theta, double theta_ref) {
  double d = std::fmod(theta - theta_ref, 2.0 * kPi);  // (-2pi, 2pi)
  if (d < -kPi) d += 2.0 * kPi;
  if (d >= kPi) d -= 2.0 * kPi;
  return theta_ref + d;
}

JoukowskiExact::JoukowskiExact(double xz, double yz, double a)
    : xz_(xz), yz_(yz), a_(a), c_(0.0), zeta0_(xz, yz) {
  if (!(a > std::abs(yz)) || !(xz < 0.0))
    throw std::invalid_argument("JoukowskiExact: need xz < 0 and a > |yz|");
  c_ = std::sqrt(a * a - yz * yz) - std::abs(xz);
  if (!(c_ > 0.0)) throw std::invalid_argument("JoukowskiExact: c <= 0");
  // The circle passes through zeta = c: c - zeta0 = a e^{i theta_TE}.
  theta_te_ = std::atan2(-yz, c_ - xz);

  // Leading edge: global minimum of x(theta) = Re z; dense scan then Newton
  // on dx/dtheta = 0.
  const int ns = 8192;
  double best = 1e300, tb = 0.0;
  for (int j = 1; j < ns; ++j) {
    const double t = theta_te_ + 2.0 * kPi * j / ns;
    const double x = mapRaw(zeta(t)).real();
    if (x < best) {
      best = x;
      tb = t;
    }
  }
  double t = tb;
  for (int it = 0; it < 50; ++it) {
    const cplx zt = zeta(t);
    const cplx e = a_ * std::exp(cplx(0.0, t));  // zeta - zeta0
    const cplx dz = 1.0 - c_ * c_ / (zt * zt);
    const cplx d2z = 2.0 * c_ * c_ / (zt * zt * zt);
    const cplx zth = dz * cplx(0.0, 1.0) * e;                 // dz/dtheta
    const cplx ztt = d2z * (cplx(0.0, 1.0) * e) * (cplx(0.0, 1.0) * e) - dz * e;
    const double step = zth.real() / ztt.real();
    t -= step;
    if (std::abs(step) < 1e-16) break;
  }
  theta_le_ = t;
  xmin_ = mapRaw(zeta(theta_le_)).real();
  chord_ = 2.0 * c_ - xmin_;
}

cplx JoukowskiExact::zeta(double theta) const {
  return zeta0_ + a_ * std::exp(cplx(0.0, theta));
}
cplx JoukowskiExact::mapRaw(cplx z) const { return z + c_ * c_ / z; }
cplx JoukowskiExact::mapNormalised(cplx z) const {
  return (mapRaw(z) - xmin_) / chord_;
}
cplx JoukowskiExact::dZdzeta(cplx z) const {
  return (1.0 - c_ * c_ / (z * z)) / chord_;
}
cplx JoukowskiExact::zetaFromNormalised(cplx Z) const {
  const cplx z = Z * chord_ + xmin_;
  const cplx r = std::sqrt(z * z - 4.0 * c_ * c_);
  const cplx z1 = 0.5 * (z + r), z2 = 0.5 * (z - r);
  return std::abs(z1 - zeta0_) >= std::abs(z2 - zeta0_) ? z1 : z2;
}

Vec2 JoukowskiExact::surface(double theta) const {
  const cplx Z = mapNormalised(zeta(theta));
  return {Z.real(), Z.imag()};
}

Vec2 JoukowskiExact::surfaceTangent(double theta) const {
  const cplx zt = zeta(theta);
  const cplx d = dZdzeta(zt) * cplx(0.0, 1.0) * a_ * std::exp(cplx(0.0, theta));
  return {d.real(), d.imag()};
}

Vec2 JoukowskiExact::quarterChordPoint() const {
  const Vec2 le = leadingEdge();
  return {0.25, 0.75 * le.y};
}

double JoukowskiExact::areaNormalised() const {
  // A = 1/2 \oint (X dY - Y dX), trapezoid on a smooth periodic integrand.
  const int n = 4096;
  double s = 0.0;
  for (int j = 0; j < n; ++j) {
    const double t = theta_te_ + 2.0 * kPi * j / n;
    const Vec2 p = surface(t), d = surfaceTangent(t);
    s += p.x * d.y - p.y * d.x;
  }
  return 0.5 * s * 2.0 * kPi / n;
}

double JoukowskiExact::thetaAtX(double x, Side side) const {
  // Upper: X decreases from 1 (theta_TE) to 0 (theta_LE).
  // Lower: X increases from 0 (theta_LE) to 1 (theta_TE + 2 pi).
  double lo = side == Side::upper ? theta_te_ : theta_le_;
  double hi = side == Side::upper ? theta_le_ : theta_te_ + 2.0 * kPi;
  if (x <= 0.0) return theta_le_;
  if (x >= 1.0) return side == Side::upper ? theta_te_ : theta_te_ + 2.0 * kPi;
  const double sgn = side == Side::upper ? -1.0 : 1.0;  // sign of dX/dtheta
  for (int it = 0; it < 200 && hi - lo > 1e-16 * (1.0 + std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    const double g = sgn * (surface(mid).x - x);
    if (g > 0.0)
      hi = mid;
    else
      lo = mid;
  }
  return 0.5 * (lo + hi);
}

double JoukowskiExact::thetaNearest(Vec2 p) const {
  const int ns = 4096;
  const double h = 2.0 * kPi / ns;
  double best = 1e300, tb = theta_te_;
  for (int j = 0; j < ns; ++j) {
    const double t = theta_te_ + h * j;
    const Vec2 s = surface(t);
    const double d2 = (s.x - p.x) * (s.x - p.x) + (s.y - p.y) * (s.y - p.y);
    if (d2 < best) {
      best = d2;
      tb = t;
    }
  }
  // Stationarity of the squared distance: g = (S - p) . S_theta = 0.
  auto g = [&](double t) {
    const Vec2 s = surface(t), d = surfaceTangent(t);
    return (s.x - p.x) * d.x + (s.y - p.y) * d.y;
  };
  double lo = tb - h, hi = tb + h;
  double glo = g(lo), ghi = g(hi);
  if (!(glo < 0.0 && ghi > 0.0)) return tb;  // e.g. nearest point is the cusp
  for (int it = 0; it < 200 && hi - lo > 1e-16 * (1.0 + std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    if (g(mid) > 0.0)
      hi = mid;
    else
      lo = mid;
  }
  return 0.5 * (lo + hi);
}

double JoukowskiExact::circulation(double alpha, double U) const {
  return 4.0 * kPi * radiusNormalised() * U * std::sin(alpha - theta_te_);
}

double JoukowskiExact::cl(double alpha) const {
  return 8.0 * kPi * radiusNormalised() * std::sin(alpha - theta_te_);
}

double JoukowskiExact::cmAbout(double alpha, Vec2 ref) const {
  // Raw units, U = 1, rho = 1.
  const double gam = 4.0 * kPi * a_ * std::sin(alpha - theta_te_);
  const cplx p(xmin_ + chord_ * ref.x, chord_ * ref.y);
  const cplx e = std::exp(cplx(0.0, -alpha));
  const double m_ccw =
      gam * ((zeta0_ - p) * e).real() - 2.0 * kPi * c_ * c_ * std::sin(2.0 * alpha);
  return -m_ccw / (0.5 * chord_ * chord_);
}

double JoukowskiExact::cmLE(double alpha) const {
  return cmAbout(alpha, leadingEdge());
}

double JoukowskiExact::cmQuarterChord(double alpha) const {
  return cmAbout(alpha, quarterChordPoint());
}

double JoukowskiExact::tangentialVelocity(double theta, double alpha,
                                          double U) const {
  const double tr = detail::reduceAbout(theta, theta_te_);
  const double sigma = tr >= theta_te_ ? 1.0 : -1.0;
  const double m = 0.5 * (tr + theta_te_);
  const cplx zt = zeta(tr);
  return -2.0 * U * sigma * std::cos(m - alpha) * std::norm(zt) /
         (a_ * std::abs(zt + c_));
}

double JoukowskiExact::surfaceSpeed(double theta, double alpha, double U) const {
  return std::abs(tangentialVelocity(theta, alpha, U));
}

double JoukowskiExact::cp(double theta, double alpha) const {
  const double q = tangentialVelocity(theta, alpha, 1.0);
  return 1.0 - q * q;
}

double JoukowskiExact::cpAtX(double x, Side side, double alpha) const {
  return cp(thetaAtX(x, side), alpha);
}

double JoukowskiExact::cpNearest(Vec2 p, double alpha) const {
  return cp(thetaNearest(p), alpha);
}

double JoukowskiExact::stagnationTheta(double alpha) const {
  return detail::reduceAbout(kPi + 2.0 * alpha - theta_te_, theta_te_ + kPi);
}

PressureForces JoukowskiExact::integratePressure(double alpha, int n) const {
  return integrateSurfacePressure([&](double t) { return cp(t, alpha); }, alpha, n);
}

}  // namespace shearfoil::testing
