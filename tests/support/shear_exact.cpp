#include "support/shear_exact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shearfoil::testing {

using detail::kPi;

struct LinearShearExact::Local {
  double tr = 0.0;     // theta reduced to [theta_TE - pi, theta_TE + pi)
  double delta = 0.0;  // tr - theta_TE
  double sigma = 1.0;  // sign(delta), +1 at delta = 0 (upper-side limit)
  double m = 0.0;      // (tr + theta_TE)/2
  cplx zeta;           // zeta(tr)
  cplx E;              // dZ/dzeta e^{i theta} / |dZ/dzeta|
  double metric = 0.0; // |zeta|^2 L / (a |zeta + c|)
};

LinearShearExact::Local LinearShearExact::local(double theta) const {
  Local l;
  const double tte = foil_.thetaTE();
  l.tr = detail::reduceAbout(theta, tte);
  l.delta = l.tr - tte;
  l.sigma = l.delta >= 0.0 ? 1.0 : -1.0;
  l.m = 0.5 * (l.tr + tte);
  l.zeta = foil_.zeta(l.tr);
  const double c = foil_.c();
  // zeta - c = 2 i a sin(delta/2) e^{i m}: the vanishing factor is removed.
  const cplx w = cplx(0.0, 1.0) * std::exp(cplx(0.0, l.m)) * (l.zeta + c) *
                 std::exp(cplx(0.0, l.tr)) / (l.zeta * l.zeta);
  l.E = l.sigma * w / std::abs(w);
  l.metric = std::norm(l.zeta) * foil_.chordZ() / (foil_.a() * std::abs(l.zeta + c));
  return l;
}

LinearShearExact::LinearShearExact(const JoukowskiExact& foil, double U0,
                                   double k, double alpha, int n_nodes)
    : foil_(foil), U0_(U0), k_(k), alpha_(alpha), n_nodes_(n_nodes) {
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  on_ = {U0 * ca, U0 * sa, -k * sa * ca, k * ca * ca, -k * sa * sa};
  solveSeries();
}

LinearShearExact::LinearShearExact(const JoukowskiExact& foil, const LinearOnset& onset,
                                   double alpha, int n_nodes)
    : foil_(foil), U0_(std::hypot(onset.u0, onset.v0)), k_(0.0), alpha_(alpha),
      n_nodes_(n_nodes), general_(true), on_(onset) {
  solveSeries();
}

LinearShearExact LinearShearExact::linearOnset(const JoukowskiExact& foil, const LinearOnset& onset,
                                               double alpha, int n_nodes) {
  return LinearShearExact(foil, onset, alpha, n_nodes);
}

void LinearShearExact::solveSeries() {
  if (n_nodes_ < 64) throw std::invalid_argument("LinearShearExact: n_nodes < 64");
  const int N = n_nodes_;
  std::vector<double> f(N);
  std::vector<cplx> root(N);  // e^{-2 pi i j / N}
  for (int j = 0; j < N; ++j) {
    const double t = 2.0 * kPi * j / N;
    const cplx Z = foil_.mapNormalised(foil_.zeta(t));
    f[j] = -psiOnset({Z.real(), Z.imag()});
    root[j] = std::polar(1.0, -2.0 * kPi * j / N);
  }
  double cmax = 0.0;
  int small_run = 0;
  for (int n = 0; n < N / 2; ++n) {
    cplx s = 0.0;
    for (int j = 0; j < N; ++j)
      s += f[j] * root[static_cast<int>((static_cast<long long>(n) * j) % N)];
    s /= static_cast<double>(N);
    if (n == 0) s = cplx(s.real(), 0.0);
    cmax = std::max(cmax, std::abs(s));
    c_.push_back(s);
    // Stop once two consecutive coefficients reach the round-off floor of the
    // direct sums (~1e-17 relative); the true coefficients decay
    // geometrically (ratio |zeta0|/a), so the rest are noise.
    if (n > 2 && std::abs(s) <= 1e-16 * cmax) {
      if (++small_run >= 2) break;
    } else {
      small_run = 0;
    }
  }
  // Kutta: d psi/d rho = 0 at theta_TE.
  const double tte = foil_.thetaTE();
  gamma_ = 0.0;
  for (std::size_t n = 1; n < c_.size(); ++n)
    gamma_ += 2.0 * static_cast<double>(n) *
              (c_[n] * std::exp(cplx(0.0, static_cast<double>(n) * tte))).real();
}

double LinearShearExact::psiOnset(Vec2 p) const {
  if (general_)
    return -on_.v0 * p.x + on_.u0 * p.y + 0.5 * (-on_.c * p.x * p.x + 2.0 * on_.a * p.x * p.y + on_.b * p.y * p.y);
  const double n = -p.x * std::sin(alpha_) + p.y * std::cos(alpha_);
  return U0_ * n + 0.5 * k_ * n * n;
}

double LinearShearExact::onsetSpeed(Vec2 p) const {
  if (general_) {
    const Vec2 v = onsetVelocity(p);
    return std::hypot(v.x, v.y);
  }
  const double n = -p.x * std::sin(alpha_) + p.y * std::cos(alpha_);
  return U0_ + k_ * n;
}

Vec2 LinearShearExact::onsetVelocity(Vec2 p) const {
  if (general_) return {on_.u0 + on_.a * p.x + on_.b * p.y, on_.v0 + on_.c * p.x - on_.a * p.y};
  const double s = onsetSpeed(p);
  return {s * std::cos(alpha_), s * std::sin(alpha_)};
}

cplx LinearShearExact::onsetGradient(Vec2 p) const {
  if (general_) {
    const Vec2 v = onsetVelocity(p);
    return {-v.y, v.x};
  }
  return cplx(0.0, 1.0) * onsetSpeed(p) * std::exp(cplx(0.0, alpha_));
}

double LinearShearExact::psiPrimeOnBody(double theta) const {
  double s = c_[0].real();
  for (std::size_t n = 1; n < c_.size(); ++n)
    s += 2.0 * (c_[n] * std::exp(cplx(0.0, static_cast<double>(n) * theta))).real();
  return s;
}

double LinearShearExact::boundaryResidual(double theta) const {
  const cplx Z = foil_.mapNormalised(foil_.zeta(theta));
  return psiPrimeOnBody(theta) + psiOnset({Z.real(), Z.imag()});
}

double LinearShearExact::dPsiDrho(double theta) const {
  const cplx zt = foil_.zeta(theta);
  const cplx Z = foil_.mapNormalised(zt);
  const cplx G = onsetGradient({Z.real(), Z.imag()});  // psi_X + i psi_Y
  const cplx dr = foil_.dZdzeta(zt) * std::exp(cplx(0.0, theta));   // dZ/d rho
  double s = (std::conj(G) * dr).real();
  const double a = foil_.a();
  for (std::size_t n = 1; n < c_.size(); ++n)
    s -= 2.0 * static_cast<double>(n) / a *
         (c_[n] * std::exp(cplx(0.0, static_cast<double>(n) * theta))).real();
  return s + gamma_ / a;
}

double LinearShearExact::psiPrime(Vec2 p) const {
  const cplx zt = foil_.zetaFromNormalised(cplx(p.x, p.y));
  const cplx s = zt - cplx(foil_.xz(), foil_.yz());
  const double a = foil_.a();
  const cplx q = a / s;
  cplx qn = 1.0;
  double r = c_[0].real();
  for (std::size_t n = 1; n < c_.size(); ++n) {
    qn *= q;
    r += 2.0 * (std::conj(c_[n]) * qn).real();
  }
  return r + gamma_ * std::log(std::abs(s) / a);
}

double LinearShearExact::psiTotal(Vec2 p) const { return psiOnset(p) + psiPrime(p); }

Vec2 LinearShearExact::velocity(Vec2 p) const {
  // psi' = Re F, F = c0 + sum 2 conj(c_n) (a/s)^n + gamma log s;
  // u' - i v' = i dF/dZ = i F'(zeta) / Z'(zeta).
  const cplx zt = foil_.zetaFromNormalised(cplx(p.x, p.y));
  const cplx s = zt - cplx(foil_.xz(), foil_.yz());
  const double a = foil_.a();
  const cplx q = a / s;
  cplx qn = 1.0;
  cplx dF = gamma_ / s;
  for (std::size_t n = 1; n < c_.size(); ++n) {
    qn *= q;
    dF -= 2.0 * static_cast<double>(n) * std::conj(c_[n]) * qn / s;
  }
  const cplx w = cplx(0.0, 1.0) * dF / foil_.dZdzeta(zt);
  const Vec2 on = onsetVelocity(p);
  return {on.x + w.real(), on.y - w.imag()};
}

double LinearShearExact::tangentialVelocity(double theta) const {
  const Local l = local(theta);
  const cplx Z = foil_.mapNormalised(l.zeta);
  const cplx G = onsetGradient({Z.real(), Z.imag()});
  const double on = (std::conj(G) * l.E).real();  // (d psi_on/d rho)/|Z'|
  // (d psi'/d rho)/|Z'| = -(sigma/a) metric sum 2n Re(i c_n e^{i n m}) D_n,
  // D_n = sin(n delta/2)/sin(delta/2).
  const double sh = std::sin(0.5 * l.delta);
  double s = 0.0;
  for (std::size_t n = 1; n < c_.size(); ++n) {
    const double dn = static_cast<double>(n);
    const double D = sh == 0.0 ? dn : std::sin(0.5 * dn * l.delta) / sh;
    s += 2.0 * dn *
         (cplx(0.0, 1.0) * c_[n] * std::exp(cplx(0.0, dn * l.m))).real() * D;
  }
  const double pert = -(l.sigma / foil_.a()) * l.metric * s;
  return -(on + pert);
}

double LinearShearExact::surfaceSpeed(double theta) const {
  return std::abs(tangentialVelocity(theta));
}

double LinearShearExact::cp(double theta, double Q, double Uref) const {
  const double q = tangentialVelocity(theta);
  return (Q * Q - q * q) / (Uref * Uref);
}

double LinearShearExact::cpAtX(double x, Side side, double Q, double Uref) const {
  return cp(foil_.thetaAtX(x, side), Q, Uref);
}

double LinearShearExact::cpNearest(Vec2 p, double Q, double Uref) const {
  return cp(foil_.thetaNearest(p), Q, Uref);
}

double LinearShearExact::circulation() const {
  return 2.0 * kPi * gamma_ - onsetVorticity() * foil_.areaNormalised();
}

double LinearShearExact::circulationLineIntegral(int n) const {
  const double tte = foil_.thetaTE();
  double s = 0.0;
  for (int j = 0; j < n; ++j) {
    const double t = tte + 2.0 * kPi * j / n;
    const Vec2 d = foil_.surfaceTangent(t);
    s += tangentialVelocity(t) * std::hypot(d.x, d.y);
  }
  return -s * 2.0 * kPi / n;  // clockwise positive
}

double LinearShearExact::stagnationTheta() const {
  // v_t < 0 on the upper surface near the TE and > 0 on the lower: find the
  // first - to + change going counter-clockwise from the TE.
  const double tte = foil_.thetaTE();
  const int ns = 4096;
  double prev_t = tte + 2.0 * kPi / ns, prev_v = tangentialVelocity(prev_t);
  for (int j = 2; j < ns; ++j) {
    const double t = tte + 2.0 * kPi * j / ns;
    const double v = tangentialVelocity(t);
    if (prev_v < 0.0 && v >= 0.0) {
      double lo = prev_t, hi = t;
      for (int it = 0; it < 200 && hi - lo > 1e-16 * (1.0 + std::abs(hi)); ++it) {
        const double mid = 0.5 * (lo + hi);
        if (tangentialVelocity(mid) < 0.0)
          lo = mid;
        else
          hi = mid;
      }
      return 0.5 * (lo + hi);
    }
    prev_t = t;
    prev_v = v;
  }
  throw std::runtime_error("LinearShearExact: no stagnation point found");
}

double LinearShearExact::stagnationStreamlineY(double x_up) const {
  auto g = [&](double y) { return psiTotal({x_up, y}); };
  const double y0 = x_up * std::tan(alpha_);
  const double h = 0.02;
  double lo = 0.0, hi = 0.0;
  bool found = false;
  const double g0 = g(y0);
  if (g0 == 0.0) return y0;
  for (int j = 1; j <= 100000 && !found; ++j) {
    for (int side : {-1, 1}) {
      const double ya = y0 + side * (j - 1) * h, yb = y0 + side * j * h;
      if ((g(ya) < 0.0) != (g(yb) < 0.0)) {
        lo = std::min(ya, yb);
        hi = std::max(ya, yb);
        found = true;
        break;
      }
    }
  }
  if (!found) throw std::runtime_error("LinearShearExact: dividing streamline not found");
  const bool inc = g(hi) > g(lo);
  for (int it = 0; it < 200 && hi - lo > 1e-15 * (1.0 + std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    if ((g(mid) > 0.0) == inc)
      hi = mid;
    else
      lo = mid;
  }
  return 0.5 * (lo + hi);
}

double LinearShearExact::stagnationStreamlineSpeed(double x_up) const {
  return onsetSpeed({x_up, stagnationStreamlineY(x_up)});
}

PressureForces LinearShearExact::pressureForces(double Q, double Uref, int n) const {
  return foil_.integrateSurfacePressure([&](double t) { return cp(t, Q, Uref); }, alpha_, n);
}

}  // namespace shearfoil::testing
