// The .dat airfoil coordinate files (Selig and Lednicer formats) that a
// case's coordinates airfoil may carry as text.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "shearfoil/solver.hpp"

namespace shearfoil::contract {

// The points of a .dat file. Selig: an optional name line, then "x y" pairs
// trailing edge -> upper -> leading edge -> lower -> trailing edge. Lednicer:
// a name line, a line with the two counts ("17. 17."), the upper surface
// leading edge -> trailing edge, a blank line, the lower surface leading edge
// -> trailing edge; converted to Selig order (the shared leading-edge point
// kept once). Lines starting with '#' are ignored. On failure `error` names
// the line: "line 7: expected two numbers, found \"0.5\"".
struct dat_airfoil {
  std::string name;                  // the name line, if any
  bool lednicer = false;             // which format was recognised
  std::vector<solver::vec2> points;  // Selig order; empty on error
  std::string error;                 // empty on success
};
dat_airfoil parse_dat(std::string_view text);

}  // namespace shearfoil::contract
