// Exact solution for a Joukowski airfoil in LINEAR SHEAR (constant onset
// vorticity), by conformal mapping to the circle and a Fourier series.
//
// Independent of the solver library: only <cmath>/<complex>/<vector>.
//
// All quantities in the NORMALISED coordinates of JoukowskiExact (leading
// edge X = 0, trailing edge (1, 0), chord 1).
//
// Onset flow: speed U(n) = U0 + k n along (cos alpha, sin alpha), where
// n = -X sin alpha + Y cos alpha is measured from the origin (X, Y) = (0, 0)
// (for alpha = 0: U(Y) = U0 + k Y, V = 0). Onset vorticity omega0 = -k.
//   psi_onset = U0 n + k n^2 / 2,  u = d psi/dY, v = -d psi/dX.
// Since the vorticity is constant and convected, the perturbation psi' is
// harmonic outside the body. On the circle |zeta - zeta0| = a (rho = a):
//   psi'(a, theta) = f(theta) := -psi_onset(Z(zeta(theta)))
// (so the total psi = 0 on the body), with the exterior extension
//   psi' = c_0 + sum_{n>=1} 2 Re(c_n (a/rho)^n e^{i n theta}) + gamma ln(rho/a),
// c_n the Fourier coefficients of f (f = sum_n c_n e^{i n theta}), computed by
// direct sums on N equispaced nodes. The Kutta condition (finite speed at the
// cusp, where dZ/dzeta = 0) requires the NORMAL derivative d psi/d rho to
// vanish at theta_TE (the tangential one vanishes identically because
// psi = const on the body):  gamma = sum_n 2 n Re(c_n e^{i n theta_TE}).
// Surface velocity: v_t = -(d psi/d rho)/|dZ/dzeta| along increasing theta
// (counter-clockwise), with the TE 0/0 cancelled analytically.
//
// Pressure: the body is one streamline, so p + rho q^2/2 is constant on it;
// Cp = (Q^2 - q^2)/Uref^2 with a caller-given total-head speed Q. On a closed
// body the constant Q^2 term integrates to zero in every force and moment,
// so Cl, Cd and Cm depend on Uref only, never on Q.
//
// General linear onset (constant vorticity, e.g. a linear vertical draft):
//   u = u0 + a X + b Y,  v = v0 + c X - a Y   (divergence free),
//   psi_onset = -v0 X + u0 Y + (-c X^2 + 2 a X Y + b Y^2)/2,  omega0 = c - b.
// The same series applies unchanged (the perturbation is still harmonic);
// alpha then only sets the lift/drag axes of pressureForces. Built by
// LinearShearExact::linearOnset; the linear-shear constructor is the special
// case u0 = U0 cos(alpha), v0 = U0 sin(alpha), b = k cos^2, c = -k sin^2,
// a = -k sin cos.
#pragma once

#include <vector>

#include "support/joukowski_exact.hpp"

namespace shearfoil::testing {

struct LinearOnset {
  double u0 = 0.0, v0 = 0.0, a = 0.0, b = 0.0, c = 0.0;
};

class LinearShearExact {
 public:
  // n_nodes: Fourier nodes on the circle (>= 64; default 2048). Coefficients
  // are kept until two consecutive ones fall below 1e-16 of the largest.
  LinearShearExact(const JoukowskiExact& foil, double U0, double k,
                   double alpha, int n_nodes = 2048);

  // General linear onset (see the header comment); alpha: lift/drag axes.
  static LinearShearExact linearOnset(const JoukowskiExact& foil, const LinearOnset& onset,
                                      double alpha, int n_nodes = 2048);

  const JoukowskiExact& foil() const { return foil_; }
  double U0() const { return U0_; }
  double k() const { return k_; }
  double alpha() const { return alpha_; }
  double onsetVorticity() const { return general_ ? on_.c - on_.b : -k_; }

  // Onset field (normalised coordinates).
  double psiOnset(Vec2 p) const;
  Vec2 onsetVelocity(Vec2 p) const;
  double onsetSpeed(Vec2 p) const;  // U0 + k n (general onset: |velocity|)

  // Fourier data of f(theta) = -psi_onset on the body: c_0 .. c_M.
  const std::vector<cplx>& fourier() const { return c_; }
  int nodes() const { return n_nodes_; }
  double logCoefficient() const { return gamma_; }  // gamma (Kutta)

  // Perturbation stream function on the body (series, any theta), and the
  // boundary-condition residual psi'(theta) + psi_onset(Z(theta)) (should be
  // ~1e-15 everywhere, not just at the nodes).
  double psiPrimeOnBody(double theta) const;
  double boundaryResidual(double theta) const;
  // d psi_total / d rho on the circle (raw rho): zero at theta_TE (Kutta).
  double dPsiDrho(double theta) const;

  // Exterior field at a normalised point outside the body.
  double psiPrime(Vec2 p) const;
  double psiTotal(Vec2 p) const;   // = 0 on the body
  Vec2 velocity(Vec2 p) const;     // total velocity (onset + perturbation)

  // Surface velocity along increasing theta (ccw), finite at the TE (the
  // theta = theta_TE value is the upper-side limit; the lower-side limit has
  // the opposite sign and the same magnitude).
  double tangentialVelocity(double theta) const;
  double surfaceSpeed(double theta) const;
  double cp(double theta, double Q, double Uref) const;  // (Q^2 - q^2)/Uref^2
  double cpAtX(double x, Side side, double Q, double Uref) const;
  double cpNearest(Vec2 p, double Q, double Uref) const;

  // Circulation around the body, clockwise positive:
  //   Gamma = -\oint v . dl (ccw) = 2 pi gamma + k * Area.
  double circulation() const;
  // The same by trapezoidal quadrature of v_t |dZ/dtheta| (independent check).
  double circulationLineIntegral(int n = 4096) const;

  // Front stagnation point (v_t = 0 away from the TE), by bisection.
  double stagnationTheta() const;

  // Height Y where the body (psi = 0) streamline crosses the vertical line
  // X = x_upstream (x_upstream < 0, upstream), and the onset speed there.
  // NOTE: with circulation the dividing streamline drifts logarithmically
  // upstream (psi' ~ gamma ln r), so this depends on x_upstream.
  double stagnationStreamlineY(double x_upstream) const;
  double stagnationStreamlineSpeed(double x_upstream) const;

  // Surface-pressure integral with Cp = (Q^2 - q^2)/Uref^2 (trapezoid over
  // theta; the integrand is analytic and periodic, so this is spectrally
  // accurate). Q is irrelevant for the results (see above) but is accepted so
  // that the integral is literally the one with the caller's Cp.
  PressureForces pressureForces(double Q, double Uref, int n = 4096) const;

 private:
  // Unit vector E = (dZ/dzeta e^{i theta}) / |dZ/dzeta| and the factor
  // |zeta|^2 L / (a |zeta + c|) = 2 sin(delta/2)/|dZ/dzeta|, with sigma and
  // m, evaluated stably at the reduced angle.
  struct Local;
  Local local(double theta) const;
  LinearShearExact(const JoukowskiExact& foil, const LinearOnset& onset, double alpha, int n_nodes);
  void solveSeries();
  cplx onsetGradient(Vec2 p) const;  // psi_X + i psi_Y of the onset

  JoukowskiExact foil_;
  double U0_, k_, alpha_;
  int n_nodes_;
  std::vector<cplx> c_;
  double gamma_ = 0.0;
  bool general_ = false;
  LinearOnset on_;  // the onset in general form (also set for linear shear)
};

}  // namespace shearfoil::testing
