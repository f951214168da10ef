// Self-test of the exact reference solutions (tests/support). Everything here
// is checked against independent formulas, brute force, or internal
// consistency; nothing uses the solver library.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "support/joukowski_exact.hpp"
#include "support/karman_trefftz_exact.hpp"
#include "support/shear_exact.hpp"

namespace {

using shearfoil::testing::cplx;
using shearfoil::testing::JoukowskiExact;
using shearfoil::testing::KarmanTrefftzExact;
using shearfoil::testing::KarmanTrefftzShearExact;
using shearfoil::testing::LinearShearExact;
using shearfoil::testing::PressureForces;
using shearfoil::testing::Side;
using shearfoil::testing::Vec2;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

JoukowskiExact symmetric() { return JoukowskiExact(-0.092376, 0.0, 1.092376); }
JoukowskiExact cambered() { return JoukowskiExact(-0.05, 0.05, 0.5); }

// Brute-force raw chord (max x - min x over a dense sample of the raw map).
double bruteChord(double xz, double yz, double a) {
  const double c = std::sqrt(a * a - yz * yz) - std::abs(xz);
  double xmin = 1e300, xmax = -1e300;
  const int n = 400000;
  for (int j = 0; j < n; ++j) {
    const cplx zt = cplx(xz, yz) + a * std::exp(cplx(0.0, 2.0 * kPi * j / n));
    const double x = (zt + c * c / zt).real();
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
  }
  return xmax - xmin;
}

// The dissertation's formula (JOUKAR): C = sqrt(a^2 - yz^2) - |xz|,
// BB = atan(yz/(xz - C)); Cl = 8 pi a sin(alpha + |BB|) / chord.
double dissertationCl(double xz, double yz, double a, double alpha) {
  const double c = std::sqrt(a * a - yz * yz) - std::abs(xz);
  const double bb = std::atan(yz / (xz - c));
  return 8.0 * kPi * a * std::sin(alpha + std::abs(bb)) / bruteChord(xz, yz, a);
}

// Naive uniform-flow surface speed |w'(zeta)| / |z'(zeta)| (raw plane).
double naiveSpeed(const JoukowskiExact& f, double theta, double alpha) {
  const cplx s = f.a() * std::exp(cplx(0.0, theta));
  const cplx zt = cplx(f.xz(), f.yz()) + s;
  const double gam = 4.0 * kPi * f.a() * std::sin(alpha - f.thetaTE());
  const cplx dw = std::exp(cplx(0.0, -alpha)) -
                  std::exp(cplx(0.0, alpha)) * f.a() * f.a() / (s * s) +
                  cplx(0.0, gam / (2.0 * kPi)) / s;
  const cplx dz = 1.0 - f.c() * f.c() / (zt * zt);
  return std::abs(dw) / std::abs(dz);
}

void report(const char* name, double v) {
  std::printf("  [exact] %-48s = %.12f\n", name, v);
  ::testing::Test::RecordProperty(name, std::to_string(v));
}

// ---------------------------------------------------------------- geometry --

TEST(supportJoukowskiGeometry, SeedConstantsAndNormalisation) {
  const JoukowskiExact cam = cambered(), sym = symmetric();
  EXPECT_NEAR(cam.chordZ(), 1.808421, 1e-6);  // dissertation's chord
  EXPECT_NEAR(cam.chordZ(), bruteChord(-0.05, 0.05, 0.5), 1e-9);
  EXPECT_NEAR(sym.chordZ(), bruteChord(-0.092376, 0.0, 1.092376), 1e-9);
  EXPECT_NEAR(std::abs(cam.zeroLiftAlpha()) / kDeg, 5.7392, 1e-4);
  EXPECT_NEAR(sym.c(), 1.0, 1e-15);
  EXPECT_NEAR(sym.thetaLE(), kPi, 1e-12);
  for (const JoukowskiExact* f : {&cam, &sym}) {
    const Vec2 te = f->surface(f->thetaTE());
    EXPECT_NEAR(te.x, 1.0, 1e-14);
    EXPECT_NEAR(te.y, 0.0, 1e-14);
    EXPECT_NEAR(f->leadingEdge().x, 0.0, 1e-14);
    double xmin = 1e300, xmax = -1e300;
    for (int j = 0; j < 200000; ++j) {
      const Vec2 p = f->surface(2.0 * kPi * j / 200000);
      xmin = std::min(xmin, p.x);
      xmax = std::max(xmax, p.x);
    }
    EXPECT_GE(xmin, -1e-14);
    EXPECT_LE(xmin, 1e-9);
    EXPECT_LE(xmax, 1.0 + 1e-14);
  }
  EXPECT_GT(cam.leadingEdge().y, 0.0);  // y is not shifted
  report("cambered chord (z-plane)", cam.chordZ());
  report("cambered Y_LE (normalised)", cam.leadingEdge().y);
  report("symmetric chord (z-plane)", sym.chordZ());
}

TEST(supportJoukowskiGeometry, SurfacesMonotoneAndInverse) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    // X monotone on each side.
    double prev = 2.0;
    for (int j = 0; j <= 2000; ++j) {
      const double t = f.thetaTE() + (f.thetaLE() - f.thetaTE()) * j / 2000.0;
      const double x = f.surface(t).x;
      EXPECT_LE(x, prev + 1e-15);
      prev = x;
    }
    prev = -1.0;
    for (int j = 0; j <= 2000; ++j) {
      const double t = f.thetaLE() + (f.thetaTE() + 2.0 * kPi - f.thetaLE()) * j / 2000.0;
      const double x = f.surface(t).x;
      EXPECT_GE(x, prev - 1e-15);
      prev = x;
    }
    for (double x : {1e-6, 0.01, 0.1, 0.25, 0.5, 0.9, 0.999}) {
      const double tu = f.thetaAtX(x, Side::upper), tl = f.thetaAtX(x, Side::lower);
      EXPECT_NEAR(f.surface(tu).x, x, 1e-14);
      EXPECT_NEAR(f.surface(tl).x, x, 1e-14);
      EXPECT_GT(f.surface(tu).y, f.surface(tl).y);
      // Nearest-point search from slightly off the surface.
      const Vec2 p = f.surface(tu), d = f.surfaceTangent(tu);
      const double h = std::hypot(d.x, d.y);
      const Vec2 off{p.x + 1e-3 * d.y / h, p.y - 1e-3 * d.x / h};  // outward
      EXPECT_NEAR(f.thetaNearest(off), tu, 1e-9);
    }
  }
}

// ------------------------------------------------------------ uniform flow --

TEST(supportJoukowskiUniform, ClAgainstDissertationAndFormula) {
  const JoukowskiExact cam = cambered(), sym = symmetric();
  EXPECT_NEAR(cam.cl(0.0), 0.6949, 5e-4);
  for (double al : {0.0, 4.0, 10.0}) {
    EXPECT_NEAR(cam.cl(al * kDeg), dissertationCl(-0.05, 0.05, 0.5, al * kDeg), 1e-9);
    EXPECT_NEAR(sym.cl(al * kDeg), dissertationCl(-0.092376, 0.0, 1.092376, al * kDeg), 1e-9);
  }
  // Circulation consistent with Kutta-Joukowski (chord 1): Cl = 2 Gamma / U.
  EXPECT_NEAR(cam.cl(0.1), 2.0 * cam.circulation(0.1, 1.0), 1e-14);
  EXPECT_NEAR(cam.cl(0.1), 2.0 * cam.circulation(0.1, 3.0) / 3.0, 1e-14);
  EXPECT_NEAR(sym.cl(10.0 * kDeg), 1.183328703, 1e-9);
  EXPECT_NEAR(cam.cl(4.0 * kDeg), 1.175483009, 1e-9);
  EXPECT_NEAR(cam.cl(0.0), 0.694880961, 1e-9);
  report("symmetric Cl(10 deg)", sym.cl(10.0 * kDeg));
  report("cambered Cl(0 deg)", cam.cl(0.0));
  report("cambered Cl(4 deg)", cam.cl(4.0 * kDeg));
  report("cambered zero-lift alpha (deg)", cam.zeroLiftAlpha() / kDeg);
}

TEST(supportJoukowskiUniform, BlasiusMomentEqualsPressureIntegral) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double al : {0.0, 4.0, 10.0, -6.0}) {
      const PressureForces p = f.integratePressure(al * kDeg);
      EXPECT_NEAR(p.cl, f.cl(al * kDeg), 1e-10);
      EXPECT_NEAR(p.cd, 0.0, 1e-12);
      EXPECT_NEAR(p.cm_le, f.cmLE(al * kDeg), 1e-10);
      EXPECT_NEAR(p.cm_c4, f.cmQuarterChord(al * kDeg), 1e-10);
    }
  }
  const JoukowskiExact cam = cambered(), sym = symmetric();
  EXPECT_NEAR(sym.cmLE(0.0), 0.0, 1e-15);
  EXPECT_NEAR(sym.cmLE(10.0 * kDeg), -0.295328423, 1e-9);
  EXPECT_NEAR(sym.cmQuarterChord(10.0 * kDeg), -0.003990602, 1e-9);
  EXPECT_NEAR(cam.cmLE(0.0), -0.331771975, 1e-9);
  EXPECT_NEAR(cam.cmLE(4.0 * kDeg), -0.454883685, 1e-9);
  EXPECT_NEAR(cam.cmQuarterChord(0.0), -0.158051735, 1e-9);
  // Nose-up positive: a positively lifting section has Cm_le < 0, ~ -Cl/4.
  EXPECT_NEAR(sym.cmLE(10.0 * kDeg), -sym.cl(10.0 * kDeg) / 4.0, 0.01);
  report("symmetric Cm_le(10 deg)", sym.cmLE(10.0 * kDeg));
  report("symmetric Cm_c4(10 deg)", sym.cmQuarterChord(10.0 * kDeg));
  report("cambered Cm_le(0 deg)", cam.cmLE(0.0));
  report("cambered Cm_le(4 deg)", cam.cmLE(4.0 * kDeg));
  report("cambered Cm_c4(0 deg)", cam.cmQuarterChord(0.0));
  report("cambered Cm_c4(4 deg)", cam.cmQuarterChord(4.0 * kDeg));
}

TEST(supportJoukowskiUniform, SpeedStagnationAndTrailingEdge) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double al : {0.0, 4.0, 10.0}) {
      const double a = al * kDeg;
      const double ts = f.stagnationTheta(a);
      EXPECT_NEAR(f.cp(ts, a), 1.0, 1e-14);
      EXPECT_LT(f.tangentialVelocity(ts - 1e-3, a), 0.0);  // upper: towards TE
      EXPECT_GT(f.tangentialVelocity(ts + 1e-3, a), 0.0);
      // Closed form vs naive |w'|/|z'| away from the TE.
      for (int j = 1; j < 64; ++j) {
        const double t = f.thetaTE() + 2.0 * kPi * j / 64.0;
        EXPECT_NEAR(f.surfaceSpeed(t, a), naiveSpeed(f, t, a), 1e-12);
      }
      // Finite, continuous speed at the cusp; closed-form limit
      // q_TE = U cos(theta_TE - alpha) c / a.
      const double qte = std::cos(f.thetaTE() - a) * f.c() / f.a();
      EXPECT_NEAR(f.surfaceSpeed(f.thetaTE(), a), qte, 1e-14);
      EXPECT_NEAR(f.surfaceSpeed(f.thetaTE() + 1e-9, a), qte, 1e-8);
      EXPECT_NEAR(f.surfaceSpeed(f.thetaTE() - 1e-9, a), qte, 1e-8);
      EXPECT_NEAR(naiveSpeed(f, f.thetaTE() + 1e-6, a), qte, 1e-5);
      EXPECT_NEAR(naiveSpeed(f, f.thetaTE() - 1e-6, a), qte, 1e-5);
      // cpAtX on both sides returns the point's own Cp.
      const double tu = f.thetaAtX(0.3, Side::upper);
      EXPECT_NEAR(f.cpAtX(0.3, Side::upper, a), f.cp(tu, a), 1e-15);
      EXPECT_NEAR(f.cpNearest(f.surface(tu), a), f.cp(tu, a), 1e-9);
    }
  }
  // Lift sign: suction on the upper surface at positive alpha.
  const JoukowskiExact sym = symmetric();
  EXPECT_LT(sym.cpAtX(0.3, Side::upper, 10.0 * kDeg), sym.cpAtX(0.3, Side::lower, 10.0 * kDeg));
}

// ------------------------------------------------------------ linear shear --

TEST(supportLinearShear, ZeroShearReproducesUniform) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double al : {0.0, 4.0, 10.0}) {
      const double a = al * kDeg;
      const double U0 = 2.5;
      const LinearShearExact s(f, U0, 0.0, a);
      for (int j = 0; j < 257; ++j) {
        const double t = f.thetaTE() + 2.0 * kPi * (j + 0.37) / 257.0;
        EXPECT_NEAR(s.surfaceSpeed(t), f.surfaceSpeed(t, a, U0), 1e-10 * U0);
        EXPECT_NEAR(s.tangentialVelocity(t), f.tangentialVelocity(t, a, U0), 1e-10 * U0);
      }
      EXPECT_NEAR(s.surfaceSpeed(f.thetaTE()), f.surfaceSpeed(f.thetaTE(), a, U0), 1e-10);
      EXPECT_NEAR(s.circulation(), f.circulation(a, U0), 1e-10);
      const PressureForces p = s.pressureForces(U0, U0);
      EXPECT_NEAR(p.cl, f.cl(a), 1e-10);
      EXPECT_NEAR(p.cm_le, f.cmLE(a), 1e-10);
      EXPECT_NEAR(p.cm_c4, f.cmQuarterChord(a), 1e-10);
    }
  }
}

TEST(supportLinearShear, BoundaryConditionAndFourierConvergence) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double k : {-0.5, 0.5, 1.0}) {
      for (double al : {0.0, 8.0}) {
        const int N = 2048;
        const LinearShearExact s(f, 1.0, k, al * kDeg, N);
        double worst = 0.0;
        for (int j = 0; j < N; j += 3)  // points between the Fourier nodes
          worst = std::max(worst, std::abs(s.boundaryResidual(2.0 * kPi * (j + 0.5) / N)));
        for (int j = 0; j < 1000; ++j)
          worst = std::max(worst, std::abs(s.boundaryResidual(0.001 + 2.0 * kPi * j / 1000.0 * 0.9993)));
        EXPECT_LT(worst, 1e-10);
        EXPECT_LT(worst, 1e-14);
        // Geometric decay of the coefficients (rate ~ |zeta0|/a: the pole of
        // c^2/zeta at zeta = 0), so few of them are needed. Products of
        // geometric series decay like n r^n, hence the margin on the rate.
        const auto& c = s.fourier();
        const double ratio = std::abs(cplx(f.xz(), f.yz())) / f.a();
        ASSERT_GT(c.size(), 16u);
        EXPECT_LT(c.size(), 60u);
        const double rate = std::pow(std::abs(c[16]) / std::abs(c[8]), 1.0 / 8.0);
        EXPECT_GT(rate, ratio);
        EXPECT_LT(rate, 1.25 * ratio);
        EXPECT_LT(std::abs(c.back()), 1e-15 * std::abs(c[1]));
        // Independence of the node count.
        const LinearShearExact s2(f, 1.0, k, al * kDeg, 256);
        EXPECT_NEAR(s2.logCoefficient(), s.logCoefficient(), 1e-14);
        EXPECT_NEAR(s2.surfaceSpeed(1.234), s.surfaceSpeed(1.234), 1e-13);
      }
    }
  }
}

TEST(supportLinearShear, KuttaCirculationAndFieldConsistency) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double k : {-0.5, 0.5, 1.0}) {
      for (double al : {0.0, 6.0}) {
        const LinearShearExact s(f, 1.0, k, al * kDeg);
        const double tte = f.thetaTE();
        // Kutta: d psi/d rho vanishes at the TE, and the naive speed
        // |d psi/d rho| / |dZ/dzeta| stays finite, matching the cancelled form.
        EXPECT_NEAR(s.dPsiDrho(tte), 0.0, 1e-13);
        for (double eps : {1e-3, 1e-5, -1e-5, -1e-3}) {
          const double t = tte + eps;
          const double naive = std::abs(s.dPsiDrho(t)) / std::abs(f.dZdzeta(f.zeta(t)));
          EXPECT_NEAR(naive, s.surfaceSpeed(t), 1e-7 * (1.0 + s.surfaceSpeed(t)));
        }
        EXPECT_NEAR(s.surfaceSpeed(tte + 1e-9), s.surfaceSpeed(tte - 1e-9), 1e-8);
        EXPECT_NEAR(s.surfaceSpeed(tte), s.surfaceSpeed(tte + 2.0 * kPi - 1e-12), 1e-10);
        // Circulation: velocity line integral vs 2 pi gamma + k A.
        EXPECT_NEAR(s.circulationLineIntegral(), s.circulation(), 1e-10);
        EXPECT_NEAR(s.circulationLineIntegral(512), s.circulation(), 1e-10);
        // Exterior field: finite-difference velocity and vorticity of psi.
        for (const Vec2 p : {Vec2{-0.3, 0.2}, Vec2{0.5, 0.3}, Vec2{1.2, -0.1}, Vec2{0.4, -0.4}}) {
          const double h = 1e-5;
          const Vec2 v = s.velocity(p);
          const double u_fd = (s.psiTotal({p.x, p.y + h}) - s.psiTotal({p.x, p.y - h})) / (2 * h);
          const double v_fd = -(s.psiTotal({p.x + h, p.y}) - s.psiTotal({p.x - h, p.y})) / (2 * h);
          EXPECT_NEAR(v.x, u_fd, 1e-8);
          EXPECT_NEAR(v.y, v_fd, 1e-8);
          const double H = 1e-3;
          const double lap = (s.psiTotal({p.x + H, p.y}) + s.psiTotal({p.x - H, p.y}) +
                              s.psiTotal({p.x, p.y + H}) + s.psiTotal({p.x, p.y - H}) -
                              4.0 * s.psiTotal(p)) / (H * H);
          EXPECT_NEAR(-lap, s.onsetVorticity(), 1e-5);  // omega = -lap psi = -k
        }
        // On the body: velocity tangent, magnitude = surface speed.
        for (int j = 1; j < 16; ++j) {
          const double t = tte + 2.0 * kPi * j / 16.0;
          const cplx zt = cplx(f.xz(), f.yz()) + f.a() * (1.0 + 1e-12) * std::exp(cplx(0.0, t));
          const cplx Z = f.mapNormalised(zt);
          const Vec2 v = s.velocity({Z.real(), Z.imag()});
          const Vec2 d = f.surfaceTangent(t);
          const double hd = std::hypot(d.x, d.y);
          EXPECT_NEAR((v.x * d.y - v.y * d.x) / hd, 0.0, 1e-9);  // normal component
          EXPECT_NEAR((v.x * d.x + v.y * d.y) / hd, s.tangentialVelocity(t), 1e-9);
          EXPECT_NEAR(s.psiTotal({Z.real(), Z.imag()}), 0.0, 1e-11);
        }
        // Far field: the perturbation decays like Gamma/(2 pi r).
        const Vec2 far{-200.0, 0.1};
        const Vec2 vf = s.velocity(far), vo = s.onsetVelocity(far);
        EXPECT_LT(std::hypot(vf.x - vo.x, vf.y - vo.y),
                  1.5 * std::abs(s.circulation()) / (2.0 * kPi * 200.0) + 1e-5);
        // Stagnation point: Cp = 1 with Q = Uref.
        const double ts = s.stagnationTheta();
        EXPECT_NEAR(s.tangentialVelocity(ts), 0.0, 1e-12);
        EXPECT_NEAR(s.cp(ts, 1.0, 1.0), 1.0, 1e-14);
        EXPECT_NEAR(s.cpAtX(0.4, Side::lower, 1.0, 1.0),
                    s.cp(f.thetaAtX(0.4, Side::lower), 1.0, 1.0), 1e-15);
      }
    }
  }
}

// Independent route to the forces: the steady momentum theorem on a contour
// away from the body, F = -\oint (p n + v (v.n)) ds (rho = 1), with the
// rotational Bernoulli relation p + q^2/2 = Q^2/2 + k psi (from
// grad(p + q^2/2) = -omega grad psi, omega = -k; psi = 0 on the body). Uses
// only the exterior series (velocity(), psiTotal()), not the surface formulas.
TEST(supportLinearShear, MomentumTheoremMatchesSurfacePressure) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double k : {0.0, -0.5, 0.5, 1.0}) {
      for (double al : {0.0, 6.0}) {
        const double a = al * kDeg, U0 = 1.0, Q = 1.3;
        const LinearShearExact s(f, U0, k, a);
        const Vec2 le = f.leadingEdge();
        for (double R : {1.6, 3.0}) {
          const int n = 2048;
          double fx = 0.0, fy = 0.0, m = 0.0;
          for (int j = 0; j < n; ++j) {
            const double t = 2.0 * kPi * j / n;
            const cplx zt = cplx(f.xz(), f.yz()) + R * f.a() * std::exp(cplx(0.0, t));
            const cplx Z = f.mapNormalised(zt);
            const cplx dZ = f.dZdzeta(zt) * cplx(0.0, 1.0) * R * f.a() * std::exp(cplx(0.0, t));
            const Vec2 p{Z.real(), Z.imag()};
            const Vec2 v = s.velocity(p);
            const double q2 = v.x * v.x + v.y * v.y;
            const double pr = 0.5 * Q * Q + k * s.psiTotal(p) - 0.5 * q2;
            const double nx = dZ.imag(), ny = -dZ.real();  // n ds / d theta
            const double vn = v.x * nx + v.y * ny;
            const double gx = -(pr * nx + v.x * vn), gy = -(pr * ny + v.y * vn);
            fx += gx;
            fy += gy;
            m += (p.x - le.x) * gy - (p.y - le.y) * gx;  // ccw moment
          }
          const double w = 2.0 * kPi / n, qref = 0.5 * U0 * U0;
          fx *= w / qref;
          fy *= w / qref;
          m *= w / qref;
          const PressureForces pf = s.pressureForces(Q, U0);
          EXPECT_NEAR(fy * std::cos(a) - fx * std::sin(a), pf.cl, 1e-11);
          EXPECT_NEAR(fx * std::cos(a) + fy * std::sin(a), pf.cd, 1e-11);
          EXPECT_NEAR(-m, pf.cm_le, 1e-11);
        }
      }
    }
  }
}

TEST(supportLinearShear, LiftStructureInShear) {
  const JoukowskiExact sym = symmetric(), cam = cambered();
  // Symmetric airfoil at alpha = 0: lift exactly linear (odd) in the shear.
  const double clp = LinearShearExact(sym, 1.0, 0.5, 0.0).pressureForces(1.0, 1.0).cl;
  const double clm = LinearShearExact(sym, 1.0, -0.5, 0.0).pressureForces(1.0, 1.0).cl;
  const double clq = LinearShearExact(sym, 1.0, 0.25, 0.0).pressureForces(1.0, 1.0).cl;
  EXPECT_NEAR(clp, -clm, 1e-12);
  EXPECT_NEAR(clp, 2.0 * clq, 1e-12);
  EXPECT_GT(clp, 0.0);  // favourable (clockwise, omega0 = -k < 0) shear
  EXPECT_NEAR(clp, 0.077866984, 1e-8);
  // Drag-free; Q does not affect forces or moments.
  for (double k : {-0.5, 0.5, 1.0}) {
    const LinearShearExact s(cam, 1.0, k, 4.0 * kDeg);
    const PressureForces a = s.pressureForces(1.0, 1.0), b = s.pressureForces(1.7, 1.0);
    EXPECT_NEAR(a.cd, 0.0, 1e-12);
    EXPECT_NEAR(a.cl, b.cl, 1e-12);
    EXPECT_NEAR(a.cm_le, b.cm_le, 1e-12);
  }
  // Forces are quadratic in k at fixed U0 (third difference vanishes).
  auto cl = [&](double k) { return LinearShearExact(cam, 1.0, k, 4.0 * kDeg).pressureForces(1.0, 1.0).cl; };
  EXPECT_NEAR(cl(0.9) - 3.0 * cl(0.6) + 3.0 * cl(0.3) - cl(0.0), 0.0, 1e-11);
  // Scaling: (U0, k) -> (s U0, s k) leaves Cl (based on U0) unchanged.
  EXPECT_NEAR(LinearShearExact(cam, 5.26, 1.0, 0.0).pressureForces(5.26, 5.26).cl,
              LinearShearExact(cam, 1.0, 1.0 / 5.26, 0.0).pressureForces(1.0, 1.0).cl, 1e-12);

  // Dissertation's linear-shear case U = 5.26 + Y (cambered, alpha = 0).
  const LinearShearExact lin(cam, 5.26, 1.0, 0.0);
  const PressureForces f = lin.pressureForces(5.26, 5.26);
  EXPECT_NEAR(f.cl, 0.7374, 0.01 * 0.7374);  // panel result of Fig. 5.11
  EXPECT_NEAR(f.cl, 0.738473506, 1e-8);
  // Dividing streamline upstream: psi = 0 there; it drifts logarithmically.
  const double y5 = lin.stagnationStreamlineY(-5.0), y50 = lin.stagnationStreamlineY(-50.0);
  EXPECT_NEAR(lin.psiTotal({-5.0, y5}), 0.0, 1e-12);
  EXPECT_LT(y50, y5);
  const double us5 = lin.stagnationStreamlineSpeed(-5.0);
  const PressureForces fs = lin.pressureForces(us5, us5);
  EXPECT_NEAR(fs.cl, f.cl * (5.26 / us5) * (5.26 / us5), 1e-12);

  report("sym shear Cl(alpha 0, U0 1, k +0.5)", clp);
  report("sym shear Cl(alpha 0, U0 1, k -0.5)", clm);
  report("sym shear Gamma(k +0.5)", LinearShearExact(sym, 1.0, 0.5, 0.0).circulation());
  report("sym shear Cm_le(k +0.5)", LinearShearExact(sym, 1.0, 0.5, 0.0).pressureForces(1, 1).cm_le);
  report("cam shear Cl(U0 5.26, k 1), Uref=U0", f.cl);
  report("cam shear Cm_le(U0 5.26, k 1), Uref=U0", f.cm_le);
  report("cam shear Gamma(U0 5.26, k 1)", lin.circulation());
  for (double xu : {-1.0, -2.0, -4.5, -5.0, -10.0, -50.0}) {
    const double us = lin.stagnationStreamlineSpeed(xu);
    std::printf("  [exact] x_up=%6.1f  Y_dividing=%.6f  U_s=%.6f  Cl(Q=Uref=U_s)=%.6f\n", xu,
                lin.stagnationStreamlineY(xu), us, lin.pressureForces(us, us).cl);
  }
}

// ------------------------------------------------------- Karman-Trefftz --

// With exponent 2 the Karman-Trefftz map is the Joukowski map: the two
// classes, written independently (closed-form Joukowski formulas and Fourier
// series of the whole onset, against the general map, tanh-sinh quadrature
// and the closed-form harmonic extension of the map's singular part), agree.
TEST(supportKarmanTrefftz, ExponentTwoIsTheJoukowskiAirfoil) {
  for (const auto& [xz, yz, a] : {std::array<double, 3>{-0.092376, 0.0, 1.092376}, {-0.05, 0.05, 0.5}}) {
    const KarmanTrefftzExact kt(xz, yz, a, 2.0);
    const JoukowskiExact j(xz, yz, a);
    EXPECT_NEAR(kt.chordZ(), j.chordZ(), 1e-13 * j.chordZ());
    EXPECT_NEAR(kt.areaNormalised(), j.areaNormalised(), 1e-13);
    for (double t = 0.05; t < 6.28; t += 0.37) {
      const Vec2 p = kt.surface(t), q = j.surface(t);
      EXPECT_NEAR(p.x, q.x, 1e-14);
      EXPECT_NEAR(p.y, q.y, 1e-14);
      EXPECT_NEAR(kt.tangentialVelocity(t, 0.1), j.tangentialVelocity(t, 0.1), 1e-13);
    }
    for (double al : {-5.0, 0.0, 4.0, 10.0}) {
      EXPECT_NEAR(kt.integratePressure(al * kDeg).cl, j.cl(al * kDeg), 1e-12);
      for (double k : {-0.5, 0.2}) {
        const KarmanTrefftzShearExact s(kt, 1.0, k, al * kDeg);
        const LinearShearExact e(j, 1.0, k, al * kDeg);
        for (double t = 0.05; t < 6.28; t += 0.37)
          EXPECT_NEAR(s.tangentialVelocity(t), e.tangentialVelocity(t), 1e-9);
        EXPECT_NEAR(s.pressureForces(1.0, 1.0).cl, e.pressureForces(1.0, 1.0).cl, 1e-9);
        EXPECT_NEAR(s.circulation(), e.circulation(), 1e-10);
      }
    }
  }
}

TEST(supportKarmanTrefftz, FiniteTrailingEdgeAngleGeometry) {
  const KarmanTrefftzExact kt(-0.092376, 0.0, 1.092376, 1.9);
  EXPECT_NEAR(kt.trailingEdgeAngle(), 18.0 * kDeg, 1e-14);
  // The two surfaces leave the trailing edge at +-tau/2 (symmetric section):
  // chord from the TE to a point at distance h along each surface.
  for (double d : {1e-4, -1e-4}) {
    const Vec2 p = kt.surface(kt.thetaTE() + d);
    EXPECT_NEAR(std::atan2(std::abs(p.y), 1.0 - p.x), 9.0 * kDeg, 0.05 * 9.0 * kDeg);
  }
  // Leading edge at X = 0, trailing edge at (1, 0); inverse map round trip.
  EXPECT_NEAR(kt.leadingEdge().x, 0.0, 1e-13);
  for (double t = 0.05; t < 6.28; t += 0.29) {
    const Vec2 p = kt.surface(t);
    const cplx z = kt.zetaFromNormalised(cplx(p.x, p.y));
    EXPECT_NEAR(std::abs(z - kt.zeta(t)), 0.0, 1e-12);
    EXPECT_GE(p.x, -1e-14);
    EXPECT_LE(p.x, 1.0 + 1e-14);
  }
  // Area by quadrature against a dense polygon.
  double area = 0.0;
  const int m = 200000;
  for (int j = 0; j < m; ++j) {
    const Vec2 p = kt.surface(kt.thetaTE() + 2.0 * kPi * j / m), q = kt.surface(kt.thetaTE() + 2.0 * kPi * (j + 1) / m);
    area += 0.5 * (p.x * q.y - q.x * p.y);
  }
  EXPECT_NEAR(kt.areaNormalised(), area, 1e-9);
}

TEST(supportKarmanTrefftz, UniformFlowLiftAndStagnantTrailingEdge) {
  for (double yz : {0.0, 0.05}) {
    const KarmanTrefftzExact kt(-0.092376, yz, 1.092376, 1.9);
    for (double al : {-5.0, 0.0, 4.0, 10.0}) {
      const PressureForces f = kt.integratePressure(al * kDeg);
      EXPECT_NEAR(f.cl, kt.cl(al * kDeg), 1e-12);
      EXPECT_NEAR(f.cd, 0.0, 1e-12);
      // Stagnation at a finite-angle trailing edge: v_t ~ |delta|^(2 - n).
      const double v1 = std::abs(kt.tangentialVelocity(kt.thetaTE() + 1e-4, al * kDeg));
      const double v2 = std::abs(kt.tangentialVelocity(kt.thetaTE() + 1e-8, al * kDeg));
      EXPECT_NEAR(std::log(v1 / v2) / std::log(1e4), 2.0 - 1.9, 0.01);
    }
  }
}

TEST(supportKarmanTrefftz, LinearShearBoundaryKuttaCirculationAndDrag) {
  for (double yz : {0.0, 0.05}) {
    const KarmanTrefftzExact kt(-0.092376, yz, 1.092376, 1.9);
    for (double al : {-5.0, 0.0, 10.0})
      for (double k : {-0.5, 0.2, 0.5}) {
        const KarmanTrefftzShearExact s(kt, 1.0, k, al * kDeg);
        for (double t = 0.001; t < 6.28; t += 0.0137) ASSERT_NEAR(s.boundaryResidual(t), 0.0, 1e-13) << t;
        EXPECT_NEAR(s.dPsiDrho(kt.thetaTE()), 0.0, 1e-14);
        EXPECT_NEAR(s.circulation(), s.circulationLineIntegral(), 1e-11);
        const PressureForces f = s.pressureForces(1.0, 1.0);
        EXPECT_NEAR(f.cd, 0.0, 1e-11);
        // Fourier convergence: half the nodes changes the lift by < 1e-9.
        EXPECT_NEAR(KarmanTrefftzShearExact(kt, 1.0, k, al * kDeg, 1024).pressureForces(1.0, 1.0).cl, f.cl, 1e-8);
        // Zero shear: the uniform-flow solution.
        if (k == 0.2) {
          EXPECT_NEAR(KarmanTrefftzShearExact(kt, 1.0, 0.0, al * kDeg).pressureForces(1.0, 1.0).cl, kt.cl(al * kDeg),
                      1e-11);
        }
      }
  }
  const KarmanTrefftzExact sym(-0.092376, 0.0, 1.092376, 1.9);
  report("KT n=1.9 Cl(alpha 4, uniform)", sym.cl(4.0 * kDeg));
  report("KT n=1.9 shear increment (alpha 0, k 0.2)", KarmanTrefftzShearExact(sym, 1.0, 0.2, 0.0).pressureForces(1, 1).cl);
}

}  // namespace

namespace {
using shearfoil::testing::LinearOnset;
// The linear shear U = U0 + k n along alpha, in the general linear form.
LinearOnset asLinearOnset(double U0, double k, double al) {
  const double ca = std::cos(al), sa = std::sin(al);
  return {U0 * ca, U0 * sa, -k * sa * ca, k * ca * ca, -k * sa * sa};
}
}  // namespace

// The general linear onset (u = u0 + a X + b Y, v = v0 + c X - a Y) reproduces
// every linear-shear case it contains to round-off, so the extension is the
// same solution wherever the two overlap.
TEST(supportLinearOnset, ReproducesTheLinearShearCasesToRoundOff) {
  for (const JoukowskiExact& f : {cambered(), symmetric()}) {
    for (double k : {-0.5, 0.3, 1.0}) {
      for (double al : {-5.0, 0.0, 4.0, 10.0}) {
        const LinearShearExact s(f, 1.0, k, al * kDeg);
        const LinearShearExact g = LinearShearExact::linearOnset(f, asLinearOnset(1.0, k, al * kDeg), al * kDeg);
        EXPECT_NEAR(g.onsetVorticity(), s.onsetVorticity(), 1e-15);
        EXPECT_NEAR(g.logCoefficient(), s.logCoefficient(), 1e-9 * std::abs(s.logCoefficient()) + 1e-14);
        EXPECT_NEAR(g.circulation(), s.circulation(), 1e-9 * std::abs(s.circulation()));
        const PressureForces ps = s.pressureForces(1.0, 1.0), pg = g.pressureForces(1.0, 1.0);
        EXPECT_NEAR(pg.cl, ps.cl, 1e-9 * std::abs(ps.cl));
        EXPECT_NEAR(pg.cm_le, ps.cm_le, 1e-9 * std::abs(ps.cm_le) + 1e-13);
        for (double t : {0.3, 1.7, 3.1, 4.4, 5.9}) EXPECT_NEAR(g.surfaceSpeed(t), s.surfaceSpeed(t), 1e-9);
        EXPECT_NEAR(g.stagnationTheta(), s.stagnationTheta(), 1e-9);
      }
    }
  }
}

// A linear vertical draft v = -(V0 + k X), u = U (vorticity -k): boundary
// condition, Kutta, circulation (line integral vs 2 pi gamma - omega A), and
// the exterior field's velocity and vorticity, all independently of the
// linear-shear special case.
TEST(supportLinearOnset, LinearDraftIsAnExactConstantVorticitySolution) {
  const JoukowskiExact f = cambered();
  for (double k : {-0.2, 0.2}) {
    const LinearOnset on{6.0, -0.8435, 0.0, 0.0, -k};
    const LinearShearExact s = LinearShearExact::linearOnset(f, on, 0.0);
    EXPECT_DOUBLE_EQ(s.onsetVorticity(), -k);
    double worst = 0.0;
    for (int j = 0; j < 1000; ++j) worst = std::max(worst, std::abs(s.boundaryResidual(0.001 + 2.0 * kPi * j / 1000.0)));
    EXPECT_LT(worst, 1e-13);
    EXPECT_NEAR(s.dPsiDrho(f.thetaTE()), 0.0, 1e-12);
    EXPECT_NEAR(s.circulationLineIntegral(), s.circulation(), 1e-9);
    for (const Vec2 p : {Vec2{-0.3, 0.2}, Vec2{0.5, 0.3}, Vec2{1.2, -0.1}}) {
      const double h = 1e-5;
      const Vec2 v = s.velocity(p);
      EXPECT_NEAR(v.x, (s.psiTotal({p.x, p.y + h}) - s.psiTotal({p.x, p.y - h})) / (2 * h), 1e-7);
      EXPECT_NEAR(v.y, -(s.psiTotal({p.x + h, p.y}) - s.psiTotal({p.x - h, p.y})) / (2 * h), 1e-7);
      const double H = 3e-4;  // U = 6: the 1e-3 step's truncation error is 1e-5
      const double lap = (s.psiTotal({p.x + H, p.y}) + s.psiTotal({p.x - H, p.y}) + s.psiTotal({p.x, p.y + H}) +
                          s.psiTotal({p.x, p.y - H}) - 4.0 * s.psiTotal(p)) / (H * H);
      EXPECT_NEAR(-lap, s.onsetVorticity(), 1e-5);  // omega = -laplacian psi
    }
  }
}
