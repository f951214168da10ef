// Spectral (Fourier x Chebyshev, log-polar circle plane) Euler solver for a
// Joukowski airfoil in a sheared headwind; see euler_reference.hpp for the
// formulation. Independent of the solver library: <cmath>/<complex>/<vector>.
#include "support/euler_reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shearfoil::testing {

using detail::kPi;

namespace {
// Radial stretching length (in s = ln(rho / a)) of the Chebyshev map.
constexpr double kStretch = 1.0;
}  // namespace

// ------------------------------------------------------------------ profile

HeadwindProfile HeadwindProfile::uniform(double U0) {
  HeadwindProfile p;
  p.kind_ = Kind::uniform;
  p.U0_ = U0;
  return p;
}

HeadwindProfile HeadwindProfile::linear(double U0, double K) {
  HeadwindProfile p;
  p.kind_ = Kind::linear;
  p.U0_ = U0;
  p.K_ = K;
  return p;
}

HeadwindProfile HeadwindProfile::gaussian(double U0, double amplitude, double width) {
  if (!(width > 0.0) || !(U0 > 0.0) || !(amplitude > -1.0))
    throw std::invalid_argument("HeadwindProfile::gaussian: need U0 > 0, width > 0, amplitude > -1");
  HeadwindProfile p;
  p.kind_ = Kind::gaussian;
  p.U0_ = U0;
  p.amp_ = amplitude;
  p.width_ = width;
  return p;
}

double HeadwindProfile::speed(double y) const {
  switch (kind_) {
    case Kind::uniform: return U0_;
    case Kind::linear: return U0_ + K_ * y;
    case Kind::gaussian: {
      const double q = y / width_;
      return U0_ * (1.0 + amp_ * std::exp(-q * q));
    }
  }
  return U0_;
}

double HeadwindProfile::slope(double y) const {
  switch (kind_) {
    case Kind::uniform: return 0.0;
    case Kind::linear: return K_;
    case Kind::gaussian: {
      const double q = y / width_;
      return -2.0 * U0_ * amp_ * q / width_ * std::exp(-q * q);
    }
  }
  return 0.0;
}

double HeadwindProfile::streamFunction(double y) const {
  switch (kind_) {
    case Kind::uniform: return U0_ * y;
    case Kind::linear: return U0_ * y + 0.5 * K_ * y * y;
    case Kind::gaussian:
      return U0_ * (y + amp_ * width_ * 0.5 * std::sqrt(kPi) * std::erf(y / width_));
  }
  return U0_ * y;
}

// ------------------------------------------------------------------ helpers

namespace {

// In-place radix-2 FFT, sign -1 forward (no scaling), +1 inverse; `roots`
// holds e^{-2 pi i k / n}, k < n/2.
void fft(std::vector<cplx>& a, int sign, const std::vector<cplx>& roots) {
  const int n = static_cast<int>(a.size());
  for (int i = 1, j = 0; i < n; ++i) {
    int bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (int len = 2; len <= n; len <<= 1) {
    const int half = len / 2, stride = n / len;
    for (int i = 0; i < n; i += len)
      for (int k = 0; k < half; ++k) {
        const cplx r = roots[k * stride];
        const cplx w = sign < 0 ? r : std::conj(r);
        const cplx u = a[i + k], v = a[i + k + half] * w;
        a[i + k] = u + v;
        a[i + k + half] = u - v;
      }
  }
}

// Dense LU with partial pivoting (row-major n x n), in place.
void luFactor(double* A, int* piv, int n) {
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i)
      if (std::abs(A[i * n + k]) > std::abs(A[p * n + k])) p = i;
    piv[k] = p;
    if (A[p * n + k] == 0.0) throw std::runtime_error("EulerReference: singular mode matrix");
    if (p != k)
      for (int j = 0; j < n; ++j) std::swap(A[k * n + j], A[p * n + j]);
    for (int i = k + 1; i < n; ++i) {
      const double l = A[i * n + k] / A[k * n + k];
      A[i * n + k] = l;
      for (int j = k + 1; j < n; ++j) A[i * n + j] -= l * A[k * n + j];
    }
  }
}

void luSolve(const double* A, const int* piv, int n, cplx* b) {
  // Whole rows (multipliers included) were swapped while factorising, so the
  // permutation is applied in full before the forward substitution.
  for (int k = 0; k < n; ++k)
    if (piv[k] != k) std::swap(b[k], b[piv[k]]);
  for (int k = 0; k < n; ++k)
    for (int i = k + 1; i < n; ++i) b[i] -= A[i * n + k] * b[k];
  for (int i = n - 1; i >= 0; --i) {
    cplx s = b[i];
    for (int j = i + 1; j < n; ++j) s -= A[i * n + j] * b[j];
    b[i] = s / A[i * n + i];
  }
}

}  // namespace

// ------------------------------------------------------------------ solver

EulerReference::EulerReference(const JoukowskiExact& foil, const HeadwindProfile& profile,
                               double alpha, EulerGrid grid, EulerDatum datum,
                               EulerControls controls)
    : foil_(foil), profile_(profile), alpha_(alpha), grid_(grid), datum_(datum),
      controls_(controls) {
  nt_ = grid.n_theta;
  ns_ = grid.n_radial;
  if (nt_ < 16 || (nt_ & (nt_ - 1)) != 0)
    throw std::invalid_argument("EulerReference: n_theta must be a power of two >= 16");
  if (ns_ < 8) throw std::invalid_argument("EulerReference: n_radial must be >= 8");
  const double R = grid.outer_radius * foil_.chordZ();
  if (!(R > 2.0 * foil_.a())) throw std::invalid_argument("EulerReference: outer_radius too small");
  S_ = std::log(R / foil_.a());
  h_ = 2.0 * kPi / nt_;
  eta_form_ = profile_.speed(0.0) > 0.0 && !(profile_.constantVorticity() && profile_.slope(0.0) != 0.0);
  build();

  // Iterate: u <- L^{-1} f(u) with the body condition of the current datum and
  // Kutta; the datum y_s <- stagnation height. Anderson acceleration on (u, y_s).
  y_s_ = datum_.stagnation_height ? 0.0 : datum_.y_s;
  const int n = static_cast<int>(u_.size());
  std::vector<double> f(n, 0.0), g(n);
  u_.assign(n, 0.0);
  solveLinear(f, u_);
  bodyFourier(ps_hat_);
  if (datum_.stagnation_height) {
    theta_stag_ = findStagnation();
    y_s_ = windHeight(foil_.zeta(theta_stag_));
  }
  const int depth = 6;
  std::vector<std::vector<double>> dx, dr;  // history of differences
  std::vector<double> x_prev, r_prev;
  auto pack = [&](const std::vector<double>& u, double ys) {
    std::vector<double> v(u);
    v.push_back(ys);
    return v;
  };
  std::vector<double> x = pack(u_, y_s_);
  bool converged = false;
  double res_prev = 1e300;
  for (iterations_ = 1; iterations_ <= controls_.max_iterations; ++iterations_) {
    std::copy(x.begin(), x.end() - 1, u_.begin());
    y_s_ = x.back();
    sourceTerm(u_, f);
    solveLinear(f, g);
    double ys_new = y_s_;
    if (datum_.stagnation_height) {
      std::swap(u_, g);
      bodyFourier(ps_hat_);
      theta_stag_ = findStagnation();
      ys_new = windHeight(foil_.zeta(theta_stag_));
      std::swap(u_, g);
    }
    std::vector<double> gx = pack(g, ys_new);
    std::vector<double> r(gx.size());
    double res = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      r[i] = gx[i] - x[i];
      res = std::max(res, std::abs(r[i]));
    }
    residual_ = res;
    if (res < controls_.tolerance) {
      u_ = g;
      y_s_ = ys_new;
      converged = true;
      break;
    }
    // Safeguard: when the residual grows, the history no longer describes the
    // map locally; drop it and take a damped Picard step.
    if (res > 2.0 * res_prev && !dx.empty()) {
      dx.clear();
      dr.clear();
      x_prev.clear();
      for (std::size_t i = 0; i < x.size(); ++i) x[i] += 0.5 * r[i];
      res_prev = res;
      continue;
    }
    res_prev = res;
    if (!x_prev.empty()) {
      std::vector<double> ddx(x.size()), ddr(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) {
        ddx[i] = x[i] - x_prev[i];
        ddr[i] = r[i] - r_prev[i];
      }
      dx.push_back(ddx);
      dr.push_back(ddr);
      if (static_cast<int>(dx.size()) > depth) {
        dx.erase(dx.begin());
        dr.erase(dr.begin());
      }
    }
    x_prev = x;
    r_prev = r;
    // Least squares min |r - dR c| by normal equations (m <= depth).
    const int m = static_cast<int>(dr.size());
    std::vector<double> c(m, 0.0);
    if (m > 0) {
      std::vector<double> A(m * m), b(m);
      for (int p = 0; p < m; ++p) {
        for (int q = 0; q < m; ++q) {
          double s = 0.0;
          for (std::size_t i = 0; i < r.size(); ++i) s += dr[p][i] * dr[q][i];
          A[p * m + q] = s;
        }
        double s = 0.0;
        for (std::size_t i = 0; i < r.size(); ++i) s += dr[p][i] * r[i];
        b[p] = s;
      }
      double tr = 0.0;
      for (int p = 0; p < m; ++p) tr += A[p * m + p];
      for (int p = 0; p < m; ++p) A[p * m + p] += 1e-12 * tr / m;
      std::vector<int> piv(m);
      luFactor(A.data(), piv.data(), m);
      std::vector<cplx> bc(b.begin(), b.end());
      luSolve(A.data(), piv.data(), m, bc.data());
      for (int p = 0; p < m; ++p) c[p] = bc[p].real();
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
      double v = x[i] + r[i];
      for (int p = 0; p < m; ++p) v -= c[p] * (dx[p][i] + dr[p][i]);
      x[i] = v;
    }
  }
  if (!converged)
    throw std::runtime_error("EulerReference: iteration did not converge (residual " +
                             std::to_string(residual_) + ")");
  bodyFourier(ps_hat_);
  theta_stag_ = findStagnation();
  forces();
}

void EulerReference::build() {
  // Radial Chebyshev-Gauss-Lobatto nodes x_k = cos(pi k / N), mapped to s by
  // the exponential stretching s = l (e^{kappa (1 + xi)} - 1), xi = -x,
  // kappa = ln(1 + S / l) / 2: nodes are (1 + S/l) times denser at the body
  // (k = 0), where the Fourier modes e^{-|m| s} live, than at s = S (k = N);
  // the map is entire, so Chebyshev convergence stays geometric.
  const int N = ns_, n1 = N + 1;
  const double l = kStretch, kappa = 0.5 * std::log(1.0 + S_ / l);
  s_.resize(n1);
  std::vector<double> xk(n1), dsdx(n1);
  for (int k = 0; k < n1; ++k) {
    xk[k] = std::cos(kPi * k / N);
    const double xi = -xk[k];
    s_[k] = l * (std::exp(kappa * (1.0 + xi)) - 1.0);
    dsdx[k] = -kappa * (s_[k] + l);
  }
  s_[0] = 0.0;
  s_[N] = S_;
  dmat_.assign(n1 * n1, 0.0);
  for (int i = 0; i < n1; ++i) {
    const double ci = (i == 0 || i == N) ? 2.0 : 1.0;
    double diag = 0.0;
    for (int j = 0; j < n1; ++j) {
      if (i == j) continue;
      const double cj = (j == 0 || j == N) ? 2.0 : 1.0;
      const double sgn = ((i + j) % 2 == 0) ? 1.0 : -1.0;
      const double d = ci / cj * sgn / (xk[i] - xk[j]);
      dmat_[i * n1 + j] = d;
      diag -= d;  // negative-sum trick: rows of D annihilate constants
    }
    dmat_[i * n1 + i] = diag;
  }
  for (int i = 0; i < n1; ++i)
    for (int j = 0; j < n1; ++j) dmat_[i * n1 + j] /= dsdx[i];  // d/ds = (dx/ds) d/dx
  std::vector<double> d2(n1 * n1, 0.0);
  for (int i = 0; i < n1; ++i)
    for (int k = 0; k < n1; ++k) {
      const double a = dmat_[i * n1 + k];
      for (int j = 0; j < n1; ++j) d2[i * n1 + j] += a * dmat_[k * n1 + j];
    }
  // One LU per Fourier mode m = 0 .. nt/2 - 1 (the Nyquist mode is dropped).
  const int modes = nt_ / 2;
  lu_.assign(static_cast<std::size_t>(modes) * n1 * n1, 0.0);
  piv_.assign(static_cast<std::size_t>(modes) * n1, 0);
  for (int m = 0; m < modes; ++m) {
    double* A = &lu_[static_cast<std::size_t>(m) * n1 * n1];
    for (int i = 1; i < N; ++i)
      for (int j = 0; j < n1; ++j)
        A[i * n1 + j] = d2[i * n1 + j] - (i == j ? double(m) * m : 0.0);
    A[0] = 1.0;  // Dirichlet on the body
    for (int j = 0; j < n1; ++j) A[N * n1 + j] = dmat_[N * n1 + j];
    A[N * n1 + N] += m;  // eta_s + |m| eta = 0 (m = 0: eta_s = gamma)
    luFactor(A, &piv_[static_cast<std::size_t>(m) * n1], n1);
  }
  roots_.resize(nt_ / 2);
  for (int k = 0; k < nt_ / 2; ++k) roots_[k] = std::polar(1.0, -2.0 * kPi * k / nt_);
  // Map data at each node.
  const cplx z0(foil_.xz(), foil_.yz());
  const cplx rot = std::polar(1.0, -alpha_);
  W_.resize(static_cast<std::size_t>(n1) * nt_);
  y_.resize(W_.size());
  for (int k = 0; k < n1; ++k)
    for (int j = 0; j < nt_; ++j) {
      const double th = foil_.thetaTE() + (j + 0.5) * h_;
      const cplx e = foil_.a() * std::exp(cplx(s_[k], th));
      const cplx zeta = z0 + e;
      W_[k * nt_ + j] = e * foil_.dZdzeta(zeta) * rot;
      y_[k * nt_ + j] = windHeight(zeta);
    }
  u_.assign(W_.size(), 0.0);
}

double EulerReference::windHeight(cplx zeta) const {
  return (foil_.mapNormalised(zeta) * std::polar(1.0, -alpha_)).imag();
}

// Solves u_ss + u_thth = f with the body value of the current datum, the
// exterior-harmonic far field and the Kutta condition (u_s = 0 at the
// trailing-edge angle). f's rows 0 and ns are ignored.
void EulerReference::solveLinear(const std::vector<double>& f, std::vector<double>& u) {
  const int n1 = ns_ + 1, modes = nt_ / 2;
  // Fourier coefficients, c_m = (1/N) sum_j f_j e^{-i m theta'_j},
  // theta'_j = (j + 1/2) h the angle from the trailing edge.
  std::vector<cplx> hat(static_cast<std::size_t>(n1) * modes);
  std::vector<cplx> row(nt_);
  const double psi_b = profile_.streamFunction(y_s_);
  for (int k = 0; k < n1; ++k) {
    for (int j = 0; j < nt_; ++j) {
      double v = 0.0;
      if (k == 0) {
        const double yb = y_[j];
        v = eta_form_ ? yb - y_s_ : psi_b - profile_.streamFunction(yb);
      } else if (k < ns_) {
        v = f[k * nt_ + j];
      }
      row[j] = v;
    }
    fft(row, -1, roots_);
    for (int m = 0; m < modes; ++m)
      hat[static_cast<std::size_t>(m) * n1 + k] =
          row[m] * std::polar(1.0 / nt_, -0.5 * m * h_);
  }
  // Mode solves; Kutta residual kappa = u_s(0, theta_TE) with gamma = 0.
  double kappa = 0.0;
  for (int m = 0; m < modes; ++m) {
    cplx* b = &hat[static_cast<std::size_t>(m) * n1];
    b[ns_] = 0.0;
    luSolve(&lu_[static_cast<std::size_t>(m) * n1 * n1], &piv_[static_cast<std::size_t>(m) * n1],
            n1, b);
    cplx g = 0.0;
    for (int j = 0; j < n1; ++j) g += dmat_[j] * b[j];
    kappa += (m == 0 ? 1.0 : 2.0) * g.real();
  }
  // gamma: mode 0 gets gamma * s (u_s = gamma everywhere, zero on the body).
  const double gamma = -kappa;
  for (int k = 0; k < n1; ++k) hat[k] += gamma * s_[k];
  gamma_ = gamma;
  u.assign(static_cast<std::size_t>(n1) * nt_, 0.0);
  for (int k = 0; k < n1; ++k) {
    std::fill(row.begin(), row.end(), cplx(0.0));
    for (int m = 0; m < modes; ++m) {
      const cplx c = hat[static_cast<std::size_t>(m) * n1 + k] * std::polar(1.0, 0.5 * m * h_);
      if (m == 0) {
        row[0] = c;
      } else {
        row[m] = c;
        row[nt_ - m] = std::conj(c);
      }
    }
    fft(row, +1, roots_);
    for (int j = 0; j < nt_; ++j) u[k * nt_ + j] = row[j].real();
  }
}

void EulerReference::derivatives(const std::vector<double>& u, std::vector<double>& us,
                                 std::vector<double>& ut) const {
  const int n1 = ns_ + 1, modes = nt_ / 2;
  us.assign(u.size(), 0.0);
  ut.assign(u.size(), 0.0);
  for (int k = 0; k < n1; ++k)
    for (int i = 0; i < n1; ++i) {
      const double d = dmat_[k * n1 + i];
      if (d == 0.0) continue;
      for (int j = 0; j < nt_; ++j) us[k * nt_ + j] += d * u[i * nt_ + j];
    }
  std::vector<cplx> row(nt_);
  for (int k = 0; k < n1; ++k) {
    for (int j = 0; j < nt_; ++j) row[j] = u[k * nt_ + j];
    fft(row, -1, roots_);
    // Derivative in theta: i m for m < N/2, -i m mirrored; Nyquist dropped.
    for (int m = 0; m < nt_; ++m) {
      const int mm = m < modes ? m : (m == modes ? 0 : m - nt_);
      row[m] *= cplx(0.0, static_cast<double>(mm) / nt_);
    }
    fft(row, +1, roots_);
    for (int j = 0; j < nt_; ++j) ut[k * nt_ + j] = row[j].real();
  }
}

void EulerReference::sourceTerm(const std::vector<double>& u, std::vector<double>& f) const {
  f.assign(u.size(), 0.0);
  if (!eta_form_ || profile_.constantVorticity()) return;  // harmonic
  std::vector<double> us, ut;
  derivatives(u, us, ut);
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double Y = y_[i] - u[i];
    const cplx D(us[i], -ut[i]);
    const cplx W = W_[i];
    f[i] = profile_.slope(Y) / profile_.speed(Y) * (2.0 * (D * std::conj(W)).imag() + std::norm(D));
  }
}

void EulerReference::psiDerivatives(int k, int j, double u, double us, double ut, double& psi,
                                    double& ps, double& pt) const {
  const std::size_t i = static_cast<std::size_t>(k) * nt_ + j;
  const cplx W = W_[i];
  const double y = y_[i];
  if (eta_form_) {
    const double Y = y - u, U = profile_.speed(Y);
    psi = profile_.streamFunction(Y);
    ps = U * (W.imag() - us);
    pt = U * (W.real() - ut);
  } else {
    const double U = profile_.speed(y);
    psi = profile_.streamFunction(y) + u;
    ps = U * W.imag() + us;
    pt = U * W.real() + ut;
  }
}

void EulerReference::bodyFourier(std::vector<cplx>& hat) const {
  std::vector<double> us, ut;
  derivatives(u_, us, ut);
  std::vector<cplx> row(nt_);
  for (int j = 0; j < nt_; ++j) {
    double psi, ps, pt;
    psiDerivatives(0, j, u_[j], us[j], ut[j], psi, ps, pt);
    row[j] = ps;
  }
  fft(row, -1, roots_);
  hat.assign(nt_ / 2, 0.0);
  for (int m = 0; m < nt_ / 2; ++m) hat[m] = row[m] * std::polar(1.0 / nt_, -0.5 * m * h_);
}

double EulerReference::tangentialVelocity(double theta) const {
  const double tp = theta - foil_.thetaTE();
  double ps = ps_hat_[0].real();
  for (int m = 1; m < nt_ / 2; ++m) ps += 2.0 * (ps_hat_[m] * std::polar(1.0, m * tp)).real();
  const cplx zeta = foil_.zeta(theta);
  const double Wabs = std::abs((zeta - cplx(foil_.xz(), foil_.yz())) * foil_.dZdzeta(zeta));
  return -ps / Wabs;
}

double EulerReference::surfaceSpeed(double theta) const {
  return std::abs(tangentialVelocity(theta));
}

double EulerReference::findStagnation() const {
  // psi_s on the body is > 0 on the upper surface near the trailing edge and
  // < 0 on the lower: the first + to - change counter-clockwise from the TE,
  // bracketed on a grid four times finer than the nodes and then bisected.
  auto g = [&](double tp) {
    const cplx e1 = std::polar(1.0, tp);
    cplx e = e1;
    double ps = ps_hat_[0].real();
    for (int m = 1; m < nt_ / 2; ++m, e *= e1) ps += 2.0 * (ps_hat_[m] * e).real();
    return ps;
  };
  const int n = 4 * nt_;
  const double t0 = 0.5 * h_, dt = (2.0 * kPi - h_) / n;
  double prev = g(t0);
  for (int j = 1; j <= n; ++j) {
    const double t = t0 + dt * j;
    const double v = g(t);
    if (prev > 0.0 && v <= 0.0) {
      double lo = t - dt, hi = t;
      for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (g(mid) > 0.0)
          lo = mid;
        else
          hi = mid;
      }
      return foil_.thetaTE() + 0.5 * (lo + hi);
    }
    prev = v;
  }
  throw std::runtime_error("EulerReference: no front stagnation point");
}

void EulerReference::forces() {
  // F = -sum p n dl with p = -q^2/2 and n dl = W dtheta on the body:
  // F = sum psi_s^2 / (2 conj W) h  (wind frame: Re = drag, Im = lift).
  std::vector<double> us, ut;
  derivatives(u_, us, ut);
  cplx F = 0.0;
  for (int j = 0; j < nt_; ++j) {
    double psi, ps, pt;
    psiDerivatives(0, j, u_[j], us[j], ut[j], psi, ps, pt);
    F += ps * ps / (2.0 * std::conj(W_[j]));
  }
  F *= h_;
  drag_ = F.real();
  lift_ = F.imag();
}

double EulerReference::circulation() const {
  return 2.0 * kPi * ps_hat_[0].real();  // h sum_j psi_s(0, theta_j)
}

MomentumForces EulerReference::momentumForces(double radius_chords) const {
  const double s = std::log(radius_chords * foil_.chordZ() / foil_.a());
  if (!(s > 0.0 && s < S_)) throw std::invalid_argument("momentumForces: radius outside the grid");
  // Barycentric Chebyshev interpolation in x (inverse of the radial map).
  const int N = ns_, n1 = N + 1;
  const double l = kStretch, kappa = 0.5 * std::log(1.0 + S_ / l);
  const double x = 1.0 - std::log(1.0 + s / l) / kappa;
  std::vector<double> w(n1);
  double wsum = 0.0;
  for (int k = 0; k < n1; ++k) {
    const double xk = std::cos(kPi * k / N);
    double c = ((k % 2) ? -1.0 : 1.0) * ((k == 0 || k == N) ? 0.5 : 1.0);
    c /= (x - xk);
    w[k] = c;
    wsum += c;
  }
  for (double& v : w) v /= wsum;
  std::vector<double> us, ut;
  derivatives(u_, us, ut);
  const cplx z0(foil_.xz(), foil_.yz());
  const cplx rot = std::polar(1.0, -alpha_);
  const double K = profile_.slope(0.0);
  cplx F = 0.0;
  for (int j = 0; j < nt_; ++j) {
    double u = 0.0, u_s = 0.0, u_t = 0.0;
    for (int k = 0; k < n1; ++k) {
      const std::size_t i = static_cast<std::size_t>(k) * nt_ + j;
      u += w[k] * u_[i];
      u_s += w[k] * us[i];
      u_t += w[k] * ut[i];
    }
    const double th = foil_.thetaTE() + (j + 0.5) * h_;
    const cplx e = foil_.a() * std::exp(cplx(s, th));
    const cplx zeta = z0 + e;
    const cplx W = e * foil_.dZdzeta(zeta) * rot;
    const double y = windHeight(zeta);
    double psi, ps, pt, H;
    if (eta_form_) {
      const double Y = y - u, U = profile_.speed(Y);
      psi = profile_.streamFunction(Y);
      ps = U * (W.imag() - u_s);
      pt = U * (W.real() - u_t);
      H = 0.5 * U * U;  // H(psi) = U_up(Y)^2/2 + const, since H' = -omega
    } else {
      const double U = profile_.speed(y);
      psi = profile_.streamFunction(y) + u;
      ps = U * W.imag() + u_s;
      pt = U * W.real() + u_t;
      H = K * psi;  // constant vorticity: H = K psi + const
    }
    const cplx V = std::conj(cplx(0.0, 1.0) * cplx(ps, -pt) / W);  // u + i v
    const double p = H - 0.5 * std::norm(V);
    const double vn = (std::conj(V) * W).real();  // (V . n) dl / dtheta
    F -= p * W + V * vn;
  }
  F *= h_;
  return {F.imag(), F.real()};
}

}  // namespace shearfoil::testing
