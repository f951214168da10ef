// Karman-Trefftz exact solutions (see the header for the formulation).
//
// Linear shear. The onset stream function is a quadratic in Z, and
//   psi_onset = U0 Im(u) + (k/2) Im(u)^2,  u = e^{-i alpha} Z,
//             = Im A(zeta) + (k/4) |Z - 1|^2,
//   A = U0 e^{-i alpha} Z + (k/4) i (2 Z - e^{-2 i alpha} Z^2 - 1),
// an identity in the whole plane (|Z|^2 = -1 + 2 Re Z + |Z - 1|^2, Z_TE = 1).
// A is analytic outside the circle with a double pole at infinity,
// A = alpha_2 s^2 + alpha_1 s + O(1), s = zeta - zeta0 (Z = s/L + z0 + O(1/s),
// z0 = (zeta0 - x_min)/L, because z - zeta is odd in zeta and vanishes at
// infinity). On the circle conj(s) = a^2/s, so Im(alpha_m s^m) =
// -Im(conj(alpha_m) a^{2m} s^{-m}) there, and the decaying harmonic function
// equal to -Im A on the body is E = -Im(A - P - Q), P = sum alpha_m s^m,
// Q = sum conj(alpha_m) a^{2m} s^{-m} (m = 1, 2): closed form, including the
// |theta - theta_TE|^n singularity of the map. Only the data
// -(k/4)|Z - 1|^2, which vanishes like |theta - theta_TE|^{2n} at the trailing
// edge, goes into the Fourier series (coefficients decaying like m^{-(2n+1)}).
//   psi' = E + F + gamma ln(rho/a),
//   d psi/d rho (rho = a) = (k/2) Re(conj(Z - 1) Z' e^{i theta})
//                          + Im((P' + Q') e^{i theta}) + dF/d rho + gamma/a.
#include "support/karman_trefftz_exact.hpp"

#include <cmath>
#include <stdexcept>

namespace shearfoil::testing {

using detail::kPi;

KarmanTrefftzExact::KarmanTrefftzExact(double xz, double yz, double a, double exponent)
    : a_(a), c_(0.0), n_(exponent), zeta0_(xz, yz) {
  if (!(a > std::abs(yz)) || !(xz < 0.0)) throw std::invalid_argument("KarmanTrefftzExact: need xz < 0 and a > |yz|");
  if (!(exponent > 1.0 && exponent <= 2.0)) throw std::invalid_argument("KarmanTrefftzExact: need 1 < n <= 2");
  c_ = std::sqrt(a * a - yz * yz) - std::abs(xz);
  if (!(c_ > 0.0)) throw std::invalid_argument("KarmanTrefftzExact: c <= 0");
  theta_te_ = std::atan2(-yz, c_ - xz);
  // Leading edge: minimum of Re z(theta): dense scan, then golden section.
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
  double lo = tb - 2.0 * kPi / ns, hi = tb + 2.0 * kPi / ns;
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double m1 = hi - gr * (hi - lo), m2 = lo + gr * (hi - lo);
    if (mapRaw(zeta(m1)).real() < mapRaw(zeta(m2)).real())
      hi = m2;
    else
      lo = m1;
  }
  theta_le_ = 0.5 * (lo + hi);
  xmin_ = mapRaw(zeta(theta_le_)).real();
  chord_ = n_ * c_ - xmin_;
}

double KarmanTrefftzExact::trailingEdgeAngle() const { return (2.0 - n_) * kPi; }

cplx KarmanTrefftzExact::zeta(double theta) const { return zeta0_ + a_ * std::exp(cplx(0.0, theta)); }

cplx KarmanTrefftzExact::mapRaw(cplx z) const {
  const cplx w = (z - c_) / (z + c_);
  if (w == cplx(0.0, 0.0)) return n_ * c_;
  const cplx wn = std::exp(n_ * std::log(w));
  return n_ * c_ * (1.0 + wn) / (1.0 - wn);
}

cplx KarmanTrefftzExact::mapNormalised(cplx z) const { return (mapRaw(z) - xmin_) / chord_; }

cplx KarmanTrefftzExact::dZdzeta(cplx z) const {
  // dz/dzeta = 4 n^2 c^2 w^{n-1} / ((1 - w^n)^2 (zeta + c)^2).
  const cplx w = (z - c_) / (z + c_);
  if (w == cplx(0.0, 0.0)) return 0.0;  // the trailing edge (also for n = 2)
  const cplx lw = std::log(w);
  const cplx wn = std::exp(n_ * lw), wn1 = std::exp((n_ - 1.0) * lw);
  const cplx d = (1.0 - wn) * (z + c_);
  return 4.0 * n_ * n_ * c_ * c_ * wn1 / (d * d) / chord_;
}

cplx KarmanTrefftzExact::zetaFromNormalised(cplx Z) const {
  // w^n = (z - n c)/(z + n c); arg w in (theta_TE - pi/2, theta_TE + pi/2).
  const cplx z = Z * chord_ + xmin_;
  const cplx t = (z - n_ * c_) / (z + n_ * c_);
  double arg = std::arg(t);
  const double lo = n_ * (theta_te_ - 0.5 * kPi);
  while (arg < lo) arg += 2.0 * kPi;
  while (arg >= lo + 2.0 * kPi) arg -= 2.0 * kPi;
  const cplx w = std::polar(std::pow(std::abs(t), 1.0 / n_), arg / n_);
  return c_ * (1.0 + w) / (1.0 - w);
}

Vec2 KarmanTrefftzExact::surface(double theta) const {
  const cplx Z = mapNormalised(zeta(theta));
  return {Z.real(), Z.imag()};
}

Vec2 KarmanTrefftzExact::surfaceTangent(double theta) const {
  const cplx d = dZdzeta(zeta(theta)) * cplx(0.0, 1.0) * a_ * std::exp(cplx(0.0, theta));
  return {d.real(), d.imag()};
}

Vec2 KarmanTrefftzExact::quarterChordPoint() const {
  const Vec2 le = leadingEdge();
  return {0.25, 0.75 * le.y};
}

namespace {
// tanh-sinh nodes on (0, 2 pi): delta = pi (1 + tanh(pi/2 sinh t)), t = j h.
// h = 1/256 resolves the leading-edge near-singularity of the map (a zero of
// dz/dzeta about 0.2 a inside the circle) to ~1e-12; |t| <= 3.6 reaches
// 1e-12 from the ends, where the integrands vanish or stay bounded.
template <class F>
void for_each_node(F&& f) {
  const double h = 1.0 / 256.0;
  for (int j = -922; j <= 922; ++j) {
    const double t = j * h;
    const double u = 0.5 * kPi * std::sinh(t);
    const double ch = std::cosh(u);
    const double w = h * kPi * 0.5 * kPi * std::cosh(t) / (ch * ch);
    const double e = kPi * std::exp(-std::abs(u)) / ch;  // pi (1 - tanh|u|), no cancellation
    if (e < 1e-12) continue;
    f(u >= 0.0 ? 2.0 * kPi - e : e, w);
  }
}
}  // namespace

double KarmanTrefftzExact::integrateContour(const std::function<double(double)>& f) {
  double s = 0.0;
  for_each_node([&](double delta, double w) { s += w * f(delta); });
  return s;
}

double KarmanTrefftzExact::areaNormalised() const {
  return 0.5 * integrateContour([&](double d) {
    const double t = theta_te_ + d;
    const Vec2 p = surface(t), dp = surfaceTangent(t);
    return p.x * dp.y - p.y * dp.x;
  });
}

std::vector<Vec2> KarmanTrefftzExact::seligPoints(int m) const {
  std::vector<Vec2> out;
  for (int j = 0; j <= m; ++j) out.push_back(j == 0 || j == m ? Vec2{1.0, 0.0} : surface(theta_te_ + 2.0 * kPi * j / m));
  return out;
}

double KarmanTrefftzExact::cl(double alpha) const { return 8.0 * kPi * a_ / chord_ * std::sin(alpha - theta_te_); }

double KarmanTrefftzExact::tangentialVelocity(double theta, double alpha, double U) const {
  const double d = detail::reduceAbout(theta, theta_te_) - theta_te_;
  if (d == 0.0 && n_ < 2.0) return 0.0;
  const double num = -2.0 * U * a_ / chord_ * (std::sin(theta - alpha) + std::sin(alpha - theta_te_));
  return num / (a_ * std::abs(dZdzeta(zeta(theta))));
}

double KarmanTrefftzExact::cp(double theta, double alpha) const {
  const double v = tangentialVelocity(theta, alpha);
  return 1.0 - v * v;
}

PressureForces KarmanTrefftzExact::integrateSurfacePressure(const std::function<double(double)>& cp,
                                                            double alpha) const {
  const Vec2 le = leadingEdge(), qc = quarterChordPoint();
  PressureForces f;
  for_each_node([&](double del, double w) {
    const double t = theta_te_ + del;
    const double c = cp(t) * w;
    const Vec2 p = surface(t), d = surfaceTangent(t);
    f.cx -= c * d.y;
    f.cy += c * d.x;
    f.cm_le -= c * ((p.x - le.x) * d.x + (p.y - le.y) * d.y);
    f.cm_c4 -= c * ((p.x - qc.x) * d.x + (p.y - qc.y) * d.y);
  });
  f.cl = f.cy * std::cos(alpha) - f.cx * std::sin(alpha);
  f.cd = f.cx * std::cos(alpha) + f.cy * std::sin(alpha);
  return f;
}

PressureForces KarmanTrefftzExact::integratePressure(double alpha) const {
  return integrateSurfacePressure([&](double t) { return cp(t, alpha); }, alpha);
}

// ---------------------------------------------------------------- shear

namespace {
struct laurent {
  cplx a1, a2;  // A = a2 s^2 + a1 s + O(1)
};
laurent onset_laurent(const KarmanTrefftzExact& f, double U0, double k, double alpha) {
  const double L = f.chordZ();
  const cplx I(0.0, 1.0), ea = std::exp(cplx(0.0, -alpha)), e2a = ea * ea;
  // Z(zeta) - s/L -> z0 = (zeta0 - x_min)/L at infinity (z - zeta is odd in zeta).
  const cplx z0 = (cplx(f.xz(), f.yz()) - f.xMinZ()) / L;
  laurent l;
  l.a2 = -(k / 4.0) * I * e2a / (L * L);
  l.a1 = U0 * ea / L + (k / 4.0) * I * (2.0 / L - e2a * 2.0 * z0 / L);
  return l;
}
}  // namespace

KarmanTrefftzShearExact::KarmanTrefftzShearExact(const KarmanTrefftzExact& foil, double U0, double k, double alpha,
                                                 int n_nodes)
    : foil_(foil), U0_(U0), k_(k), alpha_(alpha) {
  if (n_nodes < 64) throw std::invalid_argument("KarmanTrefftzShearExact: n_nodes < 64");
  const int N = n_nodes;
  std::vector<double> d(N);
  for (int j = 0; j < N; ++j) {
    const cplx Z = foil_.mapNormalised(foil_.zeta(2.0 * kPi * j / N));
    d[j] = -0.25 * k_ * std::norm(Z - 1.0);
  }
  for (int m = 0; m < N / 2; ++m) {
    cplx s = 0.0;
    for (int j = 0; j < N; ++j) s += d[j] * std::polar(1.0, -2.0 * kPi * static_cast<double>((static_cast<long long>(m) * j) % N) / N);
    s /= static_cast<double>(N);
    if (m == 0) s = cplx(s.real(), 0.0);
    c_.push_back(s);
  }
  // Kutta: d psi/d rho = 0 at theta_TE, with gamma = 0 first.
  gamma_ = 0.0;
  gamma_ = -foil_.a() * dPsiDrho(foil_.thetaTE());
}

double KarmanTrefftzShearExact::psiOnset(Vec2 p) const {
  const double n = -p.x * std::sin(alpha_) + p.y * std::cos(alpha_);
  return U0_ * n + 0.5 * k_ * n * n;
}

double KarmanTrefftzShearExact::onsetSpeed(Vec2 p) const {
  return U0_ + k_ * (-p.x * std::sin(alpha_) + p.y * std::cos(alpha_));
}

double KarmanTrefftzShearExact::boundaryResidual(double theta) const {
  // psi' on the body = E + F (the log term vanishes at rho = a).
  const laurent l = onset_laurent(foil_, U0_, k_, alpha_);
  const double a = foil_.a();
  const cplx zt = foil_.zeta(theta), s = zt - cplx(foil_.xz(), foil_.yz());
  const cplx Z = foil_.mapNormalised(zt);
  const cplx I(0.0, 1.0), ea = std::exp(cplx(0.0, -alpha_)), e2a = ea * ea;
  const cplx A = U0_ * ea * Z + (k_ / 4.0) * I * (2.0 * Z - e2a * Z * Z - 1.0);
  const cplx P = l.a2 * s * s + l.a1 * s;
  const cplx Q = std::conj(l.a2) * std::pow(a, 4) / (s * s) + std::conj(l.a1) * a * a / s;
  const double E = -(A - P - Q).imag();
  double F = c_[0].real();
  for (std::size_t m = 1; m < c_.size(); ++m)
    F += 2.0 * (c_[m] * std::exp(cplx(0.0, static_cast<double>(m) * theta))).real();
  return E + F + psiOnset({Z.real(), Z.imag()});
}

double KarmanTrefftzShearExact::dPsiDrho(double theta) const {
  const laurent l = onset_laurent(foil_, U0_, k_, alpha_);
  const double a = foil_.a();
  const cplx zt = foil_.zeta(theta), e = std::exp(cplx(0.0, theta));
  const cplx Z = foil_.mapNormalised(zt);
  double r = 0.5 * k_ * (std::conj(Z - 1.0) * foil_.dZdzeta(zt) * e).real();
  // Im((P' + Q') e^{i theta}) at s = a e^{i theta}: 2 Im(a1 e^{i t}) + 4 a Im(a2 e^{2 i t}).
  r += 2.0 * (l.a1 * e).imag() + 4.0 * a * (l.a2 * e * e).imag();
  for (std::size_t m = 1; m < c_.size(); ++m)
    r -= 2.0 * static_cast<double>(m) / a * (c_[m] * std::exp(cplx(0.0, static_cast<double>(m) * theta))).real();
  return r + gamma_ / a;
}

double KarmanTrefftzShearExact::tangentialVelocity(double theta) const {
  const double d = detail::reduceAbout(theta, foil_.thetaTE()) - foil_.thetaTE();
  if (d == 0.0) return 0.0;
  return -dPsiDrho(theta) / std::abs(foil_.dZdzeta(foil_.zeta(theta)));
}

double KarmanTrefftzShearExact::cp(double theta, double Q, double Uref) const {
  const double q = tangentialVelocity(theta);
  return (Q * Q - q * q) / (Uref * Uref);
}

double KarmanTrefftzShearExact::circulation() const {
  return 2.0 * kPi * gamma_ + k_ * foil_.areaNormalised();
}

double KarmanTrefftzShearExact::circulationLineIntegral() const {
  return -KarmanTrefftzExact::integrateContour([&](double del) {
    const double t = foil_.thetaTE() + del;
    const Vec2 d = foil_.surfaceTangent(t);
    return tangentialVelocity(t) * std::hypot(d.x, d.y);
  });
}

PressureForces KarmanTrefftzShearExact::pressureForces(double Q, double Uref) const {
  return foil_.integrateSurfacePressure([&](double t) { return cp(t, Q, Uref); }, alpha_);
}

}  // namespace shearfoil::testing
