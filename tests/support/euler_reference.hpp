// Independent reference solver for steady, two-dimensional, incompressible
// Euler flow past a Joukowski airfoil in a sheared headwind. It shares nothing
// with the panel method (no solver/ headers, no panels, no vortex grid): it is
// a spectral solution of the stream-function equation on the exterior of the
// airfoil's circle, mapped conformally.
//
// Physics. In steady 2-D Euler flow the vorticity is constant on streamlines,
// omega = omega(psi). The headwind far upstream is U_up(y) along the wind
// direction, y the wind-frame height (y = -X sin alpha + Y cos alpha, measured
// from the normalised origin, as tests/support/shear_exact.hpp and the panel
// solver's onset). Its stream function psi_up(y) = int_0^y U_up and vorticity
// omega_up(y) = -U_up'(y). Every streamline carries the vorticity of the
// upstream layer it came from: omega(psi) = omega_up(Y(psi)), psi_up(Y) = psi.
// The datum fixes which layer wets the body: psi_body = psi_up(y_s). Default
// ("stagnation height"): y_s equals the wind-frame height of the front
// stagnation point of the solution itself (iterated to self-consistency);
// otherwise the caller gives y_s.
//
// Formulation. With psi = psi_up(Y), Y the upstream label of the streamline
// through a point, Euler's Laplacian(psi) = -omega(psi) becomes, for the
// streamline displacement eta = y - Y,
//   Laplacian(eta) = -(U'/U)(Y) (2 eta_y - |grad eta|^2),
// which is exact. In the log-polar variable w = s + i theta of the circle
// plane (zeta = zeta0 + a e^{w}), with W = dZ_wind/dw and D = eta_s - i eta_theta,
//   eta_ss + eta_thth = (U'/U)(Y) (2 Im(D conj W) + |D|^2).
// eta stays smooth in the far field (a jet displaced by the circulation's
// logarithm is displaced uniformly across its width), so a large outer radius
// costs only a few radial points, and the right-hand side decays there like
// 1/r^2. Boundary conditions: eta = y - y_s on the body (psi = psi_up(y_s));
// at the outer radius S the exterior-harmonic condition eta_s + |m| eta = 0 for
// every Fourier mode m != 0 and, for m = 0, eta_s = gamma (the circulation's
// log term), gamma fixed by the Kutta condition: finite speed at the cusp,
// where dZ/dzeta = 0, requires d psi / d rho = 0 at the trailing-edge preimage,
// i.e. eta_s = 0 there. This requires U_up > 0 everywhere (psi_up monotone).
// A linear shear (constant vorticity, reversed flow far from the body) is
// solved in the perturbation form psi = psi_up(y) + phi instead, where phi is
// exactly harmonic; the same Kutta and far-field conditions apply.
//
// Numerics. Fourier in theta on n_theta equispaced nodes offset by half a
// spacing from the trailing-edge angle (so no node sits on the cusp),
// Chebyshev-Gauss-Lobatto in s on [0, S], S = ln(R / a) (R the outer radius in
// chords, mapped to the circle plane). Each Fourier mode is an ODE in s solved
// by a dense LU factorised once; the nonlinearity is iterated (Picard with
// Anderson acceleration), together with the stagnation-height datum.
//
// Forces. The Bernoulli constant is the same all along the body streamline, so
// the surface pressure is p = const - q^2/2 and the force is the surface
// integral of q^2/2 (spectral trapezoid in theta). momentumForces() gives the
// same force from a control-circle momentum balance (pressure from
// H(psi) = U_up(Y)^2 / 2 + const, plus momentum flux), an independent check.
// Forces are per unit density and span, in the wind frame: lift normal to the
// wind, positive up; Cl = 2 lift / (Uref^2 * chord), chord = 1.
//
// Accuracy (tests/support/euler_reference_test.cpp): uniform flow and linear
// shear agree with joukowski_exact / shear_exact to 1e-10 in Cl and surface
// speed; jets converge in outer radius, radial and angular resolution to
// better than 1e-6 in Cl at the default grid.
#pragma once

#include <vector>

#include "support/joukowski_exact.hpp"

namespace shearfoil::testing {

// Upstream headwind profile U_up(y) in the wind frame.
class HeadwindProfile {
 public:
  static HeadwindProfile uniform(double U0);
  static HeadwindProfile linear(double U0, double K);  // U0 + K y
  // U0 (1 + amplitude e^{-(y/width)^2})
  static HeadwindProfile gaussian(double U0, double amplitude, double width);

  double speed(double y) const;           // U_up(y)
  double slope(double y) const;           // U_up'(y) = -omega_up(y)
  double streamFunction(double y) const;  // psi_up(y) = int_0^y U_up
  bool constantVorticity() const { return kind_ != Kind::gaussian; }
  double referenceSpeed() const { return U0_; }  // U0

 private:
  enum class Kind { uniform, linear, gaussian };
  Kind kind_ = Kind::uniform;
  double U0_ = 1.0, K_ = 0.0, amp_ = 0.0, width_ = 1.0;
};

struct EulerGrid {
  int n_theta = 256;           // Fourier nodes (power of two, >= 16)
  int n_radial = 48;           // Chebyshev intervals in s (>= 8)
  double outer_radius = 2000;  // chords (circle-plane radius R*chord_raw)
};

struct EulerDatum {
  bool stagnation_height = true;  // y_s = height of the front stagnation point
  double y_s = 0.0;               // used when stagnation_height is false
};

struct EulerControls {
  double tolerance = 1e-11;  // on max |eta^{k+1} - eta^k| (chords) and y_s
  int max_iterations = 300;
};

// Force from a control-circle momentum balance (per unit density).
struct MomentumForces {
  double lift = 0.0, drag = 0.0;
};

class EulerReference {
 public:
  // alpha: angle of attack (radians) of the wind direction from the X axis,
  // rotating the onset about the normalised origin. Throws std::invalid_argument
  // for a bad grid, std::runtime_error if the iteration does not converge.
  EulerReference(const JoukowskiExact& foil, const HeadwindProfile& profile, double alpha,
                 EulerGrid grid = {}, EulerDatum datum = {}, EulerControls controls = {});

  const JoukowskiExact& foil() const { return foil_; }
  double alpha() const { return alpha_; }

  // Solution summary.
  double yS() const { return y_s_; }  // datum used (wind-frame height, chords)
  double bodySpeedScale() const { return profile_.speed(y_s_); }  // U_up(y_s)
  int iterations() const { return iterations_; }
  double residual() const { return residual_; }
  double logCoefficient() const { return gamma_; }  // eta_s (or phi_s) at S, mode 0

  // Forces per unit density from the surface integral of q^2/2 (wind frame).
  double lift() const { return lift_; }
  double drag() const { return drag_; }
  double cl(double Uref) const { return 2.0 * lift_ / (Uref * Uref); }

  // Momentum balance on the circle rho = a e^{s}, s = ln(r / a) for a radius r
  // given in chords (circle-plane radius r * chord_raw); 0 < s < S.
  MomentumForces momentumForces(double radius_chords) const;

  // Surface velocity along increasing theta (counter-clockwise), spectrally
  // interpolated; theta must not be the trailing-edge angle itself.
  double tangentialVelocity(double theta) const;
  double surfaceSpeed(double theta) const;
  double stagnationTheta() const { return theta_stag_; }
  // Circulation, clockwise positive: -(ccw line integral of v_t) on the body.
  double circulation() const;

 private:
  void build();
  void solveLinear(const std::vector<double>& source, std::vector<double>& u);
  void derivatives(const std::vector<double>& u, std::vector<double>& us,
                   std::vector<double>& ut) const;
  void sourceTerm(const std::vector<double>& u, std::vector<double>& f) const;
  void psiDerivatives(int k, int j, double u, double us, double ut, double& psi, double& ps,
                      double& pt) const;
  void bodyFourier(std::vector<cplx>& ps_hat) const;  // psi_s on the body
  double findStagnation() const;
  void forces();
  double windHeight(cplx zeta) const;

  JoukowskiExact foil_;
  HeadwindProfile profile_;
  double alpha_;
  EulerGrid grid_;
  EulerDatum datum_;
  EulerControls controls_;
  bool eta_form_ = true;

  int nt_ = 0, ns_ = 0;  // n_theta, radial intervals
  double S_ = 0.0, h_ = 0.0;
  std::vector<double> s_, dmat_;            // radial nodes, d/ds matrix (ns+1)^2
  std::vector<double> lu_;                  // per mode m in 0..nt/2-1: LU, row-major
  std::vector<int> piv_;
  std::vector<cplx> W_;                     // dZ_wind/ds at each node (k*nt + j)
  std::vector<double> y_;                   // wind-frame height at each node
  std::vector<double> u_;                   // the unknown (eta or phi)
  double y_s_ = 0.0, gamma_ = 0.0, theta_stag_ = 0.0;
  int iterations_ = 0;
  double residual_ = 0.0;
  double lift_ = 0.0, drag_ = 0.0;
  std::vector<cplx> ps_hat_;  // Fourier coefficients of psi_s on the body
  std::vector<cplx> roots_;   // FFT twiddles e^{-2 pi i k / n_theta}
};

}  // namespace shearfoil::testing
