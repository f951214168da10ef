// Exact (closed-form) potential-flow reference solution for a Joukowski
// airfoil in uniform flow, in the solver's normalised coordinates.
//
// Independent of the solver library: only <cmath>/<complex>.
//
// Geometry convention (identical to the solver's):
//   circle |zeta - zeta0| = a, zeta0 = (xz, yz);
//   c = sqrt(a^2 - yz^2) - |xz|   (circle passes through zeta = c);
//   raw map z = zeta + c^2/zeta (trailing edge z = 2c);
//   normalised Z = (z - x_min)/L, L = 2c - x_min (so the exact minimum-x
//   point, the leading edge, is at X = 0 and the trailing edge at (1, 0);
//   y is only scaled: a cambered leading edge has Y != 0).
// The circle angle theta parametrises the surface counter-clockwise:
//   upper surface theta in [theta_TE, theta_LE], lower in
//   [theta_LE, theta_TE + 2 pi].
// Free stream U (cos alpha, sin alpha), alpha measured from the X axis (NOT
// from the chord line, which for a cambered Joukowski airfoil runs from
// (0, Y_LE) to (1, 0)).
// Circulation is reported clockwise-positive (positive for positive lift).
// Moments are nose-up positive, nondimensionalised by 1/2 rho U^2 chord^2
// with chord = 1 (normalised).
#pragma once

#include <cmath>
#include <complex>

namespace shearfoil::testing {

using cplx = std::complex<double>;

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

enum class Side { upper, lower };

// Force and moment coefficients from a surface-pressure integral.
struct PressureForces {
  double cl = 0.0;     // perpendicular to the free stream
  double cd = 0.0;     // along the free stream (zero for exact inviscid flow)
  double cx = 0.0;     // body-axis (X) force coefficient
  double cy = 0.0;     // body-axis (Y) force coefficient
  double cm_le = 0.0;  // about the leading-edge point (0, Y_LE), nose-up +
  double cm_c4 = 0.0;  // about the quarter-chord point on the chord line
};

class JoukowskiExact {
 public:
  // Circle centre (xz, yz) and radius a (raw zeta-plane units). Requires
  // xz < 0 (thickness), a > |yz|, so the map has a single cusp at the TE.
  JoukowskiExact(double xz, double yz, double a);

  // ---- raw geometry -------------------------------------------------------
  double xz() const { return xz_; }
  double yz() const { return yz_; }
  double a() const { return a_; }
  double c() const { return c_; }               // Joukowski map constant
  double chordZ() const { return chord_; }      // L = 2c - x_min (raw units)
  double xMinZ() const { return xmin_; }        // raw x of the leading edge
  double radiusNormalised() const { return a_ / chord_; }  // a / L
  double thetaTE() const { return theta_te_; }  // atan2(-yz, c - xz)
  double thetaLE() const { return theta_le_; }  // in (theta_TE, theta_TE+2pi)
  // Angle of attack of zero lift (radians) = theta_TE; negative for positive
  // camber (the dissertation's BB = atan(yz/(xz - c))).
  double zeroLiftAlpha() const { return theta_te_; }

  cplx zeta(double theta) const;          // zeta0 + a e^{i theta}
  cplx mapRaw(cplx zeta) const;           // z = zeta + c^2/zeta
  cplx mapNormalised(cplx zeta) const;    // Z = (z - x_min)/L
  cplx dZdzeta(cplx zeta) const;          // (1 - c^2/zeta^2)/L
  // Inverse of mapNormalised on the exterior branch (|zeta - zeta0| >= a).
  cplx zetaFromNormalised(cplx Z) const;

  // ---- normalised surface -------------------------------------------------
  Vec2 surface(double theta) const;         // (X, Y)(theta)
  Vec2 surfaceTangent(double theta) const;  // d(X, Y)/d theta (ccw)
  Vec2 leadingEdge() const { return surface(theta_le_); }  // (0, Y_LE)
  Vec2 quarterChordPoint() const;           // (0.25, 0.75 Y_LE), chord line
  double areaNormalised() const;            // enclosed area (chord = 1)
  // Circle angle of the surface point with chordwise X = x (0 <= x <= 1) on
  // the given side (monotone bisection + Newton; exact to ~1e-15).
  double thetaAtX(double x, Side side) const;
  // Circle angle of the surface point nearest to p (normalised coords).
  double thetaNearest(Vec2 p) const;

  // ---- uniform flow, exact --------------------------------------------------
  // Kutta circulation, clockwise positive, in normalised units (chord 1):
  //   Gamma = 4 pi (a/L) U sin(alpha - theta_TE).
  double circulation(double alpha, double U = 1.0) const;
  // Kutta-Joukowski: Cl = 2 Gamma / (U c) = 8 pi (a/L) sin(alpha - theta_TE).
  double cl(double alpha) const;
  // Blasius-theorem moment (closed form, residue at infinity):
  //   M0_ccw = rho U Gamma Re(zeta0 e^{-i alpha}) - 2 pi rho c^2 U^2 sin 2alpha
  // about the raw origin, transferred to the reference point; nose-up +.
  double cmAbout(double alpha, Vec2 ref) const;  // ref in normalised coords
  double cmLE(double alpha) const;               // about (0, Y_LE)
  double cmQuarterChord(double alpha) const;     // about quarterChordPoint()
  // Surface velocity along the direction of increasing theta (ccw tangent);
  // cancellation of the TE 0/0 done analytically, finite everywhere:
  //   v_t = -2 U sigma cos((theta'+theta_TE)/2 - alpha) |zeta|^2/(a|zeta+c|)
  // with theta' reduced to [theta_TE - pi, theta_TE + pi), sigma = sign of
  // (theta' - theta_TE) (sigma = +1 exactly at the TE: upper-side limit).
  double tangentialVelocity(double theta, double alpha, double U = 1.0) const;
  double surfaceSpeed(double theta, double alpha, double U = 1.0) const;
  double cp(double theta, double alpha) const;  // 1 - (q/U)^2
  double cpAtX(double x, Side side, double alpha) const;
  double cpNearest(Vec2 p, double alpha) const;
  // Front stagnation point: theta = pi + 2 alpha - theta_TE.
  double stagnationTheta(double alpha) const;

  // Trapezoidal (spectrally accurate) integral of the exact Cp over the
  // circle angle: an independent check of cl()/cmLE().
  PressureForces integratePressure(double alpha, int n = 4096) const;

  // Integrates a surface pressure coefficient cp(theta) over the contour with
  // the spectrally accurate periodic trapezoid rule on n points; forces and
  // moments (about the leading edge and the quarter-chord point, nose-up +)
  // resolved for a free stream at angle alpha.
  template <class Cp>
  PressureForces integrateSurfacePressure(Cp cp, double alpha, int n) const {
    const Vec2 le = leadingEdge(), qc = quarterChordPoint();
    double cx = 0.0, cy = 0.0, mle = 0.0, mqc = 0.0;
    for (int j = 0; j < n; ++j) {
      const double t = theta_te_ + kTwoPi * j / n;
      const double c = cp(t);
      const Vec2 p = surface(t), d = surfaceTangent(t);
      cx -= c * d.y;
      cy += c * d.x;
      mle -= c * ((p.x - le.x) * d.x + (p.y - le.y) * d.y);
      mqc -= c * ((p.x - qc.x) * d.x + (p.y - qc.y) * d.y);
    }
    const double w = kTwoPi / n;
    PressureForces f;
    f.cx = cx * w;
    f.cy = cy * w;
    f.cl = f.cy * std::cos(alpha) - f.cx * std::sin(alpha);
    f.cd = f.cx * std::cos(alpha) + f.cy * std::sin(alpha);
    f.cm_le = mle * w;
    f.cm_c4 = mqc * w;
    return f;
  }
  static constexpr double kTwoPi = 6.283185307179586476925286766559;

 private:
  double xz_, yz_, a_, c_;
  cplx zeta0_;
  double theta_te_ = 0.0, theta_le_ = 0.0, xmin_ = 0.0, chord_ = 0.0;
};

// Helpers shared by the exact solutions.
namespace detail {
constexpr double kPi = 3.14159265358979323846264338327950288;
// Reduce theta to theta_ref + d, d in [-pi, pi).
double reduceAbout(double theta, double theta_ref);
}  // namespace detail

}  // namespace shearfoil::testing
