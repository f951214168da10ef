// Onset stage: the undisturbed wind field V0(x, y) the airfoil flies through,
// with its vorticity, in airfoil coordinates (chords, LE at origin).
//
// Angle of attack is applied by rotating the whole field about the leading edge
// (seed ROTATE/ROTJR): with s = x cos a + y sin a (along the wind) and
// n = -x sin a + y cos a (normal to it), the headwind U(n) blows along
// e_s = (cos a, sin a) and a draft W(s) along -e_n (down) or +e_n (up).
// Vorticity zeta = dv/dx - du/dy (counter-clockwise positive).
#pragma once

#include "shearfoil/solver/case.hpp"

namespace shearfoil::solver {

class onset_field {
 public:
  onset_field(const headwind& h, const std::optional<draft>& d, double alpha_rad, double domain_size);

  vec2 velocity(vec2 p) const;
  double vorticity(vec2 p) const;  // analytic, for checks
  // Stream function (u = d psi/dy, v = -d psi/dx), zero at the leading edge.
  double stream_function(vec2 p) const;
  // True when the vorticity is the same everywhere (uniform and linear
  // headwinds, uniform and linear drafts): then no iteration is needed.
  bool constant_vorticity() const;
  // True for a uniform headwind with no draft (or a uniform draft): the onset
  // speed is the same everywhere.
  bool uniform() const;
  // A representative speed scale: the headwind's reference speed.
  double speed_scale() const;
  double alpha() const { return alpha_; }
  bool has_draft() const { return draft_.has_value(); }
  bool draft_down() const { return draft_ && draft_->downward; }

 private:
  double headwind_speed(double n) const;
  double headwind_shear(double n) const;  // dU/dn
  double draft_speed(double s) const;
  double draft_slope(double s) const;     // dW/ds
  double headwind_integral(double n) const;  // int_0^n U
  double draft_integral(double s) const;     // int_0^s W

  headwind head_;
  std::optional<draft> draft_;
  double alpha_, ca_, sa_, size_;
};

}  // namespace shearfoil::solver
