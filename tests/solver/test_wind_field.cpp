// Wind fields: gridded interpolation (exact on bilinear fields, constant
// fields, the seed's four-corner rule against bilinear, edge clamping,
// validation) and the Oseguera-Bowles microburst (continuity in cylindrical
// form, zero radial wind on the axis, the peak outflow radius and factor,
// symmetry of the slice, the physical-target constructor).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "shearfoil/solver/wind_field.hpp"

using namespace shearfoil::solver;

namespace {

// A globally bilinear field u = a + b x + c z + d x z (and another for w).
gridded_wind bilinear_field(int nx, int nz) {
  gridded_wind g;
  g.x0 = -1000.0;
  g.z0 = 0.0;
  g.dx = 150.0;
  g.dz = 75.0;
  g.nx = nx;
  g.nz = nz;
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = g.x0 + i * g.dx, z = g.z0 + j * g.dz;
      g.u.push_back(3.0 + 0.01 * x - 0.02 * z + 1e-5 * x * z);
      g.w.push_back(-2.0 + 0.004 * x + 0.003 * z - 2e-6 * x * z);
    }
  return g;
}
double fu(double x, double z) { return 3.0 + 0.01 * x - 0.02 * z + 1e-5 * x * z; }
double fw(double x, double z) { return -2.0 + 0.004 * x + 0.003 * z - 2e-6 * x * z; }

}  // namespace

TEST(WindField, BilinearInterpolationIsExactOnBilinearFields) {
  const gridded_wind g = bilinear_field(9, 7);
  ASSERT_EQ(g.validate(), "");
  for (double x = -1000.0; x <= 200.0; x += 37.3)
    for (double z = 0.0; z <= 450.0; z += 23.9) {
      const earth_wind w = g.at(x, z);
      EXPECT_NEAR(w.u, fu(x, z), 1e-12);
      EXPECT_NEAR(w.w, fw(x, z), 1e-12);
    }
  // Its gradient is the field's.
  const auto d = g.gradient(-321.0, 111.0);
  EXPECT_NEAR(d[0], 0.01 + 1e-5 * 111.0, 1e-12);
  EXPECT_NEAR(d[1], -0.02 + 1e-5 * -321.0, 1e-12);
  EXPECT_NEAR(d[2], 0.004 - 2e-6 * 111.0, 1e-12);
  EXPECT_NEAR(d[3], 0.003 - 2e-6 * -321.0, 1e-12);
}

TEST(WindField, ConstantFieldGivesConstantWindEverywhereIncludingOutside) {
  gridded_wind g;
  g.nx = 4;
  g.nz = 3;
  g.dx = 152.4;
  g.dz = 152.4;
  g.u.assign(12, 7.5);
  g.w.assign(12, -4.25);
  ASSERT_EQ(g.validate(), "");
  for (double x : {-500.0, 0.0, 10.0, 300.0, 457.2, 2000.0})
    for (double z : {-50.0, 0.0, 100.0, 304.8, 1000.0}) {
      const earth_wind w = g.at(x, z);
      EXPECT_DOUBLE_EQ(w.u, 7.5);
      EXPECT_DOUBLE_EQ(w.w, -4.25);
    }
}

TEST(WindField, OutsideTheGridTheWindIsClampedToTheEdge) {
  const gridded_wind g = bilinear_field(5, 4);
  const double xr = g.x0 + 4 * g.dx, zt = g.z0 + 3 * g.dz;
  EXPECT_NEAR(g.at(xr + 900.0, 100.0).u, fu(xr, 100.0), 1e-12);
  EXPECT_NEAR(g.at(g.x0 - 900.0, 100.0).w, fw(g.x0, 100.0), 1e-12);
  EXPECT_NEAR(g.at(-700.0, zt + 50.0).u, fu(-700.0, zt), 1e-12);
  EXPECT_NEAR(g.at(-700.0, -50.0).u, fu(-700.0, 0.0), 1e-12);
  EXPECT_NEAR(g.at(xr + 1.0, zt + 1.0).w, fw(xr, zt), 1e-12);
  EXPECT_EQ(g.gradient(xr + 10.0, 100.0)[0], 0.0);  // no slope across a clamp
}

TEST(WindField, FourCornerRuleEqualsBilinearInsideACell) {
  // Eq. 4.7 on a grid cell: weights A_i / sum A are the bilinear weights.
  const gridded_wind g = bilinear_field(6, 6);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const double xl = g.x0 + i * g.dx, xr = xl + g.dx, zl = g.z0 + j * g.dz, zu = zl + g.dz;
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      corner_winds c;
      c.w[0] = {g.u[k], g.w[k]};
      c.w[1] = {g.u[k + 1], g.w[k + 1]};
      c.w[2] = {g.u[k + g.nx + 1], g.w[k + g.nx + 1]};
      c.w[3] = {g.u[k + g.nx], g.w[k + g.nx]};
      for (double tx : {0.0, 0.13, 0.5, 0.77, 1.0})
        for (double tz : {0.0, 0.31, 0.5, 0.9, 1.0}) {
          const double x = xl + tx * g.dx, z = zl + tz * g.dz;
          const earth_wind a = four_corner(c, xl, xr, zl, zu, x, z), b = g.at(x, z);
          EXPECT_NEAR(a.u, b.u, 1e-12);
          EXPECT_NEAR(a.w, b.w, 1e-12);
        }
    }
  // On an arbitrary (non-bilinear) grid the two still agree inside one cell.
  gridded_wind r;
  r.nx = 2;
  r.nz = 2;
  r.dx = 152.4;
  r.dz = 152.4;
  r.u = {1.0, -7.0, 4.0, 11.0};
  r.w = {-3.0, 2.0, 0.5, -9.0};
  corner_winds c;
  c.w = {earth_wind{1.0, -3.0}, earth_wind{-7.0, 2.0}, earth_wind{11.0, -9.0}, earth_wind{4.0, 0.5}};
  for (double x = 0.0; x <= 152.4; x += 15.24)
    for (double z = 0.0; z <= 152.4; z += 19.05) {
      EXPECT_NEAR(four_corner(c, 0.0, 152.4, 0.0, 152.4, x, z).u, r.at(x, z).u, 1e-12);
      EXPECT_NEAR(four_corner(c, 0.0, 152.4, 0.0, 152.4, x, z).w, r.at(x, z).w, 1e-12);
    }
  // Corners reproduce their own values; outside points are clamped.
  EXPECT_DOUBLE_EQ(four_corner(c, 0.0, 152.4, 0.0, 152.4, 0.0, 0.0).u, 1.0);
  EXPECT_DOUBLE_EQ(four_corner(c, 0.0, 152.4, 0.0, 152.4, 152.4, 152.4).w, -9.0);
  EXPECT_NEAR(four_corner(c, 0.0, 152.4, 0.0, 152.4, 500.0, -20.0).u, -7.0, 1e-12);
}

TEST(WindField, FourCornerRuleOnAnyRectangleIsExactForBilinearFields) {
  const gridded_wind g = bilinear_field(9, 7);
  const double xl = -870.0, xr = -120.0, zl = 20.0, zu = 410.0;
  corner_winds c;
  c.w = {g.at(xl, zl), g.at(xr, zl), g.at(xr, zu), g.at(xl, zu)};
  for (double x = xl; x <= xr; x += 41.0)
    for (double z = zl; z <= zu; z += 29.0) {
      EXPECT_NEAR(four_corner(c, xl, xr, zl, zu, x, z).u, fu(x, z), 1e-11);
      EXPECT_NEAR(four_corner(c, xl, xr, zl, zu, x, z).w, fw(x, z), 1e-11);
    }
}

TEST(WindField, ValidationNamesTheField) {
  gridded_wind g = bilinear_field(3, 3);
  EXPECT_EQ(g.validate(), "");
  gridded_wind a = g;
  a.nx = 1;
  EXPECT_EQ(a.validate().rfind("wind_field.size:", 0), 0u);
  a = g;
  a.u.pop_back();
  EXPECT_EQ(a.validate().rfind("wind_field.u:", 0), 0u);
  a = g;
  a.w[4] = std::nan("");
  EXPECT_EQ(a.validate().rfind("wind_field.w:", 0), 0u);
  a = g;
  a.dx = 0.0;
  EXPECT_EQ(a.validate().rfind("wind_field.dx:", 0), 0u);
  a = g;
  a.dz = -1.0;
  EXPECT_EQ(a.validate().rfind("wind_field.dz:", 0), 0u);
  a = g;
  a.x0 = INFINITY;
  EXPECT_EQ(a.validate().rfind("wind_field.origin:", 0), 0u);
  EXPECT_EQ(validate(wind_model{a}).rfind("wind_field.origin:", 0), 0u);
  microburst m = default_microburst();
  EXPECT_EQ(m.validate(), "");
  m.radius = 0.0;
  EXPECT_EQ(validate(wind_model{m}).rfind("microburst.radius:", 0), 0u);
}

TEST(WindField, UnitConversions) {
  EXPECT_DOUBLE_EQ(to_metres(length_unit::ft), 0.3048);
  EXPECT_NEAR(to_metres_per_second(speed_unit::knot) * 194.2, 99.9, 0.05);  // the seed's 100 m/s = 194.2 kt
  EXPECT_DOUBLE_EQ(to_metres_per_second(speed_unit::ft_per_s), 0.3048);
  gridded_wind g = bilinear_field(2, 2);
  g.x0 = 1000.0;
  g.dx = 500.0;
  g.u = {10.0, 20.0, 10.0, 20.0};
  g.convert_to_si(length_unit::ft, speed_unit::knot);
  EXPECT_DOUBLE_EQ(g.x0, 304.8);
  EXPECT_DOUBLE_EQ(g.dx, 152.4);
  EXPECT_NEAR(g.u[1], 20.0 * 1852.0 / 3600.0, 1e-12);
}

// ---------------------------------------------------------------- microburst

TEST(Microburst, PeakOutflowRadiusAndFactor) {
  const double xp = microburst_peak_radius_ratio(), f = microburst_peak_factor();
  std::printf("peak outflow at r/R = %.6f, u_peak = %.6f lambda R h(z)\n", xp, f);
  EXPECT_NEAR(xp, 1.1212, 5e-4);  // the transcription's value, to its precision
  EXPECT_NEAR((1.0 + 2.0 * xp * xp) * std::exp(-xp * xp), 1.0, 1e-12);
  EXPECT_NEAR(f, 0.31908, 1e-5);
  // Numerically: the peak of u(r) at several heights sits at x_p R with that value.
  const microburst m = default_microburst();
  for (double z : {30.0, 60.0, 250.0, 600.0}) {
    double best_r = 0.0, best_u = -1.0;
    for (double r = 0.0; r <= 3.0 * m.radius; r += 0.01) {
      const double u = m.radial(r, z);
      if (u > best_u) { best_u = u; best_r = r; }
    }
    const double h = std::exp(-z / m.z_star) - std::exp(-z / m.epsilon);
    EXPECT_NEAR(best_r / m.radius, xp, 2e-5);
    EXPECT_NEAR(best_u, f * m.lambda * m.radius * h, 1e-9 * best_u);
  }
}

TEST(Microburst, TargetsAreMet) {
  microburst_targets t;
  t.radius = 900.0;
  t.max_outflow = 17.0;
  t.max_outflow_altitude = 80.0;
  t.outflow_depth = 300.0;
  t.x_center = 250.0;
  const microburst m = make_microburst(t);
  EXPECT_NEAR(microburst_peak_altitude(m.z_star, m.epsilon), 80.0, 1e-8);
  // Search the (r, z) plane for the maximum outflow.
  double best = 0.0, br = 0.0, bz = 0.0;
  for (double r = 900.0; r <= 1120.0; r += 0.5)
    for (double z = 60.0; z <= 100.0; z += 0.05) {
      const double u = m.radial(r, z);
      if (u > best) { best = u; br = r; bz = z; }
    }
  EXPECT_NEAR(best, 17.0, 1e-6);
  EXPECT_NEAR(br / 900.0, microburst_peak_radius_ratio(), 1e-3);
  EXPECT_NEAR(bz, 80.0, 0.1);
  EXPECT_NEAR(m.at(250.0 + br, bz).u, best, 1e-12);
  EXPECT_THROW(make_microburst({1000.0, 10.0, 250.0, 200.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(make_microburst({-1.0, 10.0, 50.0, 200.0, 0.0}), std::invalid_argument);
  const microburst d = default_microburst();
  std::printf("default microburst: lambda = %.6f 1/s, R = %.1f m, z* = %.1f m, eps = %.4f m; "
              "downdraft on the axis at 250/750/1250/1750 ft: %.3f %.3f %.3f %.3f m/s\n",
              d.lambda, d.radius, d.z_star, d.epsilon, d.vertical(0, 76.2), d.vertical(0, 228.6),
              d.vertical(0, 381.0), d.vertical(0, 533.4));
}

TEST(Microburst, ZeroRadialWindOnTheAxisAndAtTheGround) {
  const microburst m = default_microburst();
  for (double z : {0.0, 10.0, 100.0, 500.0, 2000.0}) {
    EXPECT_EQ(m.radial(0.0, z), 0.0);
    EXPECT_EQ(m.at(m.x_center, z).u, 0.0);
    // Linear off the axis: u ~ (du/dr)(0) r.
    EXPECT_NEAR(m.radial(1e-6, z), 1e-6 * m.radial_dr(0.0, z), 1e-9 * std::abs(m.radial(1e-6, z)) + 1e-30);
  }
  for (double r : {0.0, 500.0, 1121.0, 3000.0}) {
    EXPECT_EQ(m.radial(r, 0.0), 0.0);
    EXPECT_EQ(m.vertical(r, 0.0), 0.0);
  }
  // Downdraft everywhere above the ground, strongest on the axis.
  for (double z : {50.0, 300.0, 1000.0}) {
    EXPECT_LT(m.vertical(0.0, z), 0.0);
    EXPECT_LT(m.vertical(0.0, z), m.vertical(400.0, z));
  }
  EXPECT_NEAR(m.vertical(0.0, 1e5), -m.lambda * (m.z_star - m.epsilon), 1e-9);
}

TEST(Microburst, SliceOutflowIsAntisymmetricAboutTheAxis) {
  microburst m = default_microburst();
  m.x_center = 317.0;
  for (double d : {1.0, 100.0, 1121.0, 2500.0})
    for (double z : {20.0, 76.2, 533.4}) {
      const earth_wind a = m.at(m.x_center + d, z), b = m.at(m.x_center - d, z);
      EXPECT_EQ(a.u, -b.u);
      EXPECT_EQ(a.w, b.w);
      EXPECT_GT(a.u, 0.0);  // outflow: away from the centre
      EXPECT_EQ(m.slice_vorticity(m.x_center + d, z), -m.slice_vorticity(m.x_center - d, z));
    }
}

TEST(Microburst, DivergenceFreeInCylindricalForm) {
  // (1/r) d(r u)/dr + dw/dz by central differences (step 1e-3 m), scaled by
  // the local lambda: the residual is the difference error.
  const microburst m = default_microburst();
  double worst = 0.0;
  for (double r = 50.0; r <= 3000.0; r += 137.0)
    for (double z = 5.0; z <= 1500.0; z += 61.0) {
      const double h = 1e-3;
      const double dru = ((r + h) * m.radial(r + h, z) - (r - h) * m.radial(r - h, z)) / (2 * h * r);
      const double dwz = (m.vertical(r, z + h) - m.vertical(r, z - h)) / (2 * h);
      worst = std::max(worst, std::abs(dru + dwz) / m.lambda);
      // Analytic derivatives agree with the differences.
      EXPECT_NEAR(m.radial_dr(r, z), (m.radial(r + h, z) - m.radial(r - h, z)) / (2 * h), 1e-8);
      EXPECT_NEAR(m.radial_dz(r, z), (m.radial(r, z + h) - m.radial(r, z - h)) / (2 * h), 1e-7);
      EXPECT_NEAR(m.vertical_dr(r, z), (m.vertical(r + h, z) - m.vertical(r - h, z)) / (2 * h), 1e-8);
    }
  std::printf("max |div V| / lambda (cylindrical, central differences) = %.3e\n", worst);
  EXPECT_LT(worst, 1e-8);
}

TEST(Microburst, SliceIsNotDivergenceFreeIn2DAndItsVorticityIsTheRings) {
  const microburst m = default_microburst();
  for (double x : {-2000.0, -900.0, -100.0, 150.0, 1121.0, 2600.0})
    for (double z : {30.0, 200.0, 700.0}) {
      const double h = 1e-3;
      const double div = (m.at(x + h, z).u - m.at(x - h, z).u) / (2 * h) + (m.at(x, z + h).w - m.at(x, z - h).w) / (2 * h);
      EXPECT_NEAR(div, m.slice_divergence(x, z), 1e-8);
      EXPECT_NEAR(m.slice_divergence(x, z), -m.radial(std::abs(x), z) / std::abs(x), 1e-14);
      const double zeta = (m.at(x + h, z).w - m.at(x - h, z).w) / (2 * h) - (m.at(x, z + h).u - m.at(x, z - h).u) / (2 * h);
      EXPECT_NEAR(zeta, m.slice_vorticity(x, z), 1e-8);
      EXPECT_NEAR(wind_vorticity(wind_model{m}, x, z), m.slice_vorticity(x, z), 0.0);
    }
  // On the axis the in-plane divergence is -du/dr(0) (= dw/dz / 2).
  const double h = 1e-3;
  EXPECT_NEAR(m.slice_divergence(0.0, 100.0), 0.5 * (m.vertical(0, 100 + h) - m.vertical(0, 100 - h)) / (2 * h), 1e-9);
}
