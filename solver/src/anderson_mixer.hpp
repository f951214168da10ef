// Anderson mixing (Anderson 1965; Walker & Ni 2011) for a fixed-point
// iteration x = T(x): the next iterate combines the last few residuals
// f = T(x) - x by least squares. With depth 0 this is plain relaxation
// x <- x + beta f. Used by the vorticity iteration (solve.cpp) and the
// viscous-inviscid coupling (boundary_layer.cpp). Private to the solver.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace shearfoil::solver {

class anderson_mixer {
 public:
  anderson_mixer(int depth, double beta) : depth_(depth), beta_(beta) {}
  // Returns the next iterate from x and T(x).
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& tx) {
    const Eigen::VectorXd f = tx - x;
    if (has_prev_ && depth_ > 0) {
      dx_.push_back(x - x_prev_);
      df_.push_back(f - f_prev_);
      if (static_cast<int>(dx_.size()) > depth_) {
        dx_.erase(dx_.begin());
        df_.erase(df_.begin());
      }
    }
    x_prev_ = x;
    f_prev_ = f;
    has_prev_ = true;
    Eigen::VectorXd out = x + beta_ * f;
    const int m = static_cast<int>(df_.size());
    if (m == 0) return out;
    Eigen::MatrixXd DF(f.size(), m), DX(f.size(), m);
    for (int j = 0; j < m; ++j) {
      DF.col(j) = df_[j];
      DX.col(j) = dx_[j];
    }
    const Eigen::VectorXd theta = DF.colPivHouseholderQr().solve(f);
    if (!theta.allFinite()) return out;
    out -= (DX + beta_ * DF) * theta;
    return out;
  }
  // Forgets the history (the next call is a plain relaxation step).
  void reset() {
    dx_.clear();
    df_.clear();
    has_prev_ = false;
  }

 private:
  int depth_;
  double beta_;
  bool has_prev_ = false;
  Eigen::VectorXd x_prev_, f_prev_;
  std::vector<Eigen::VectorXd> dx_, df_;
};

}  // namespace shearfoil::solver
