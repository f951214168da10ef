// Umbrella header of the shearfoil solver library.
#pragma once
#include "shearfoil/solver/case.hpp"
#include "shearfoil/solver/solve.hpp"
