// Influence stage: velocities induced by piecewise-constant source and vortex
// panels (eqs. 3.38-3.48, Appendices B and C).
//
// With the seed's scaling, panel j of source strength sigma_j induces
// (sigma_j / 2 pi) * S_j(p), where S_j(p) = int_j grad ln r ds is returned by
// source_velocity(). A vortex panel of strength gamma_j induces
// (gamma_j / 2 pi) * R(S_j(p)) with R(u, v) = (v, -u), i.e. clockwise
// circulation for gamma > 0; this is I^t = -D^n, D^t = I^n (eq. 3.48).
//
// Accuracy: exact integrals of the kernels over flat panels; the self term at a
// point on the panel is the one-sided limit from outside the body, pi along
// the normal, and the principal value ln(x/(l - x)) along the tangent
// (Appendix B), which vanishes at mid-panel: the vortex system's collocation
// points therefore sit at RCP (0.5 < RCP < 1), the control points (sources,
// surface speed) at mid-panel.
#pragma once

#include <Eigen/Dense>

#include "shearfoil/solver/geometry.hpp"

namespace shearfoil::solver {

// S_j(p) in global axes for a field point p off panel j.
vec2 source_velocity(const panel_geometry& g, int j, vec2 p);

// Influence matrices at the control points: In(i, j) = S_j(c_i) . n_i and
// It(i, j) = S_j(c_i) . t_i, self terms per Appendix B.
struct influence_matrices {
  Eigen::MatrixXd In, It;
};
influence_matrices control_point_influence(const panel_geometry& g);
// Tangential influence It(i, j) = S_j(k_i) . t_i at the vortex system's
// collocation points k_i (g.collocation), self term ln(x/(l - x)).
Eigen::MatrixXd collocation_tangential_influence(const panel_geometry& g);

// Unit-source velocity components at arbitrary points: Su(k, j), Sv(k, j).
struct field_influence {
  Eigen::MatrixXd Su, Sv;
};
field_influence point_influence(const panel_geometry& g, const std::vector<vec2>& points);

// Stream functions of panel j with unit strength at p: `source` for a unit
// source density (int theta ds, the angle of p - q measured from the angle of
// p - c, so that it is continuous outside the body when c is an interior point;
// a net source adds its own term, see stream_function below) and `vortex` for a
// unit vortex density (int ln r ds). u = d psi/dy, v = -d psi/dx.
struct panel_stream {
  double source = 0.0, vortex = 0.0;
};
panel_stream unit_stream(const panel_geometry& g, int j, vec2 p, vec2 c);

// An interior reference point for the source stream functions: on the mean
// line at mid-chord.
vec2 interior_point(const panel_geometry& g);

// Stream-function influence at arbitrary points: Ps(k, j), Pv(k, j).
struct stream_influence {
  Eigen::MatrixXd Ps, Pv;
};
stream_influence point_stream_influence(const panel_geometry& g, const std::vector<vec2>& points);

// Stream function at p of sources sigma and vortices gamma (system unknowns),
// including the net-source term (sum sigma_j l_j) * angle(p - c) with its branch
// cut running downstream from c.
double panel_stream_function(const panel_geometry& g, const Eigen::VectorXd& sigma, const Eigen::VectorXd& gamma,
                             vec2 p);

// The net-source part of the stream function alone.
double net_source_stream(const panel_geometry& g, const Eigen::VectorXd& sigma, vec2 p, vec2 c);

// Velocity induced at p by sources sigma and vortices gamma (both given as the
// system unknowns sigma/2pi, gamma/2pi).
vec2 panel_velocity(const panel_geometry& g, const Eigen::VectorXd& sigma, const Eigen::VectorXd& gamma, vec2 p);

}  // namespace shearfoil::solver
