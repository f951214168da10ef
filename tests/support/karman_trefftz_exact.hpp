// Exact potential-flow solutions for a Karman-Trefftz airfoil (finite
// trailing-edge angle) in uniform flow and in linear shear, by conformal
// mapping to the circle.
//
// Independent of the solver library: only <cmath>/<complex>/<vector>.
//
// Map: the circle |zeta - zeta0| = a through zeta = c (the same circle and c as
// JoukowskiExact: c = sqrt(a^2 - yz^2) - |xz|) is mapped by
//   z = n c (1 + w^n)/(1 - w^n),  w = (zeta - c)/(zeta + c),
// with exponent n = 2 - tau/pi for a trailing-edge angle tau (n = 2 is the
// Joukowski map zeta + c^2/zeta, cusped). The principal branch of w^n is the
// right one: the exterior of the circle maps to a w-disk touching w = 0 with
// arg w in (theta_TE - pi/2, theta_TE + pi/2). z -> zeta at infinity, so the
// free stream is the same in both planes. The trailing edge is z = n c.
// Normalised coordinates as JoukowskiExact: Z = (z - x_min)/L, L = n c - x_min,
// leading edge (minimum x) at X = 0, trailing edge at (1, 0).
//
// Uniform flow U at alpha (from the X axis): Kutta at zeta = c gives the same
// raw circulation as the Joukowski airfoil of the circle, so
//   Cl = 8 pi (a/L) sin(alpha - theta_TE),
//   v_t(theta) = -2 U (sin(theta - alpha) + sin(alpha - theta_TE)) / |dz/dzeta|
// along increasing theta (counter-clockwise); v_t -> 0 at the trailing edge
// like |theta - theta_TE|^(2 - n) (a stagnation point, finite angle).
//
// Linear shear U(n) = U0 + k n_wind along (cos alpha, sin alpha), n_wind =
// -X sin alpha + Y cos alpha from the origin (X, Y) = (0, 0), exactly as
// LinearShearExact: the perturbation stream function is harmonic outside the
// body, psi' = -psi_onset on the circle (Fourier series), plus gamma ln(rho/a)
// fixed by Kutta: d psi/d rho = 0 at theta_TE (the circle-plane velocity must
// vanish where dz/dzeta does). v_t = -(d psi/d rho)/|dZ/dzeta|.
//
// Surface integrals: the integrands behave like |theta - theta_TE|^p with
// fractional p at a finite-angle trailing edge, so the periodic trapezoid rule
// is only algebraically accurate there; integrals over the contour use
// tanh-sinh quadrature in delta = theta - theta_TE on (0, 2 pi), which is
// exponentially accurate for endpoint algebraic behaviour.
#pragma once

#include <functional>
#include <vector>

#include "support/joukowski_exact.hpp"

namespace shearfoil::testing {

class KarmanTrefftzExact {
 public:
  // Circle centre (xz, yz), radius a (raw units), exponent 1 < n <= 2.
  KarmanTrefftzExact(double xz, double yz, double a, double exponent);

  double a() const { return a_; }
  double c() const { return c_; }
  double exponent() const { return n_; }
  double xz() const { return zeta0_.real(); }
  double yz() const { return zeta0_.imag(); }
  double chordZ() const { return chord_; }    // L = n c - x_min (raw units)
  double xMinZ() const { return xmin_; }      // raw x of the leading edge
  double thetaTE() const { return theta_te_; }
  double thetaLE() const { return theta_le_; }
  double zeroLiftAlpha() const { return theta_te_; }
  // Trailing-edge angle tau = (2 - n) pi, radians.
  double trailingEdgeAngle() const;

  cplx zeta(double theta) const;
  cplx mapRaw(cplx zeta) const;
  cplx mapNormalised(cplx zeta) const;
  cplx dZdzeta(cplx zeta) const;  // (dz/dzeta)/L
  cplx zetaFromNormalised(cplx Z) const;

  Vec2 surface(double theta) const;
  Vec2 surfaceTangent(double theta) const;  // d(X, Y)/d theta
  Vec2 leadingEdge() const { return surface(theta_le_); }
  Vec2 quarterChordPoint() const;
  double areaNormalised() const;
  // Selig-order coordinates (trailing edge, upper surface, leading edge,
  // lower surface, trailing edge), m + 1 points equispaced in theta.
  std::vector<Vec2> seligPoints(int m) const;

  // Uniform flow.
  double cl(double alpha) const;  // 8 pi (a/L) sin(alpha - theta_TE)
  double tangentialVelocity(double theta, double alpha, double U = 1.0) const;
  double cp(double theta, double alpha) const;  // 1 - (v_t/U)^2
  PressureForces integratePressure(double alpha) const;

  // Integral of f(delta) over delta in (0, 2 pi) by tanh-sinh quadrature
  // (points closer than 1e-12 to either end are skipped).
  static double integrateContour(const std::function<double(double)>& f);
  // Forces from a surface pressure cp(theta), resolved for a stream at alpha.
  PressureForces integrateSurfacePressure(const std::function<double(double)>& cp, double alpha) const;

 private:
  double a_, c_, n_;
  cplx zeta0_;
  double theta_te_ = 0.0, theta_le_ = 0.0, xmin_ = 0.0, chord_ = 0.0;
};

class KarmanTrefftzShearExact {
 public:
  KarmanTrefftzShearExact(const KarmanTrefftzExact& foil, double U0, double k, double alpha, int n_nodes = 2048);

  const KarmanTrefftzExact& foil() const { return foil_; }
  double psiOnset(Vec2 p) const;
  double onsetSpeed(Vec2 p) const;
  double logCoefficient() const { return gamma_; }
  // psi' + psi_onset on the body at any theta (should be ~1e-15).
  double boundaryResidual(double theta) const;
  double dPsiDrho(double theta) const;
  double tangentialVelocity(double theta) const;
  double cp(double theta, double Q, double Uref) const;
  // Clockwise circulation 2 pi gamma + k Area, and the same by quadrature of
  // v_t |dZ/dtheta| (independent check).
  double circulation() const;
  double circulationLineIntegral() const;
  PressureForces pressureForces(double Q, double Uref) const;

 private:
  KarmanTrefftzExact foil_;
  double U0_, k_, alpha_;
  std::vector<cplx> c_;
  double gamma_ = 0.0;
};

}  // namespace shearfoil::testing
