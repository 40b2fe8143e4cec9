// Whether an estimator's covariance is its error's: the normalised estimation error squared
// NEES = e' P^-1 e of an error e against the covariance P the estimator reported. For a consistent estimate it is
// chi-square with dof = dim(e) degrees of freedom: its mean per degree of freedom is 1, and 1 % of the samples lie
// below the chi-square's 1 % quantile and 1 % above its 99 % quantile. Far more above: over-confident (sure and
// wrong); far more below, or a mean well under 1: over-cautious.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "common/chi2.h"

namespace dr {

struct NeesSum {
  long samples = 0;
  double sum = 0;             // of e' P^-1 e
  long below = 0, above = 0;  // samples under the 1 % and over the 99 % chi-square quantile
  int dof = 0;                // of the first sample (samples of another size are not counted)

  // The sample's NEES; NaN (not counted) when P is not positive definite, e or P not finite, or e's size is not dof.
  double add(const Eigen::VectorXd& e, const Eigen::MatrixXd& P) {
    const int n = static_cast<int>(e.size());
    if (n == 0 || P.rows() != n || P.cols() != n || (dof != 0 && n != dof) || !e.allFinite() || !P.allFinite())
      return std::numeric_limits<double>::quiet_NaN();
    const Eigen::LLT<Eigen::MatrixXd> llt(P);
    if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
    const double d = e.dot(llt.solve(e));
    if (!std::isfinite(d)) return d;
    dof = n;
    ++samples;
    sum += d;
    below += d < chi2Quantile01(n);
    above += d > chi2Quantile99(n);
    return d;
  }
  void add(const NeesSum& o) {
    if (o.samples == 0 || (dof != 0 && o.dof != dof)) return;
    dof = o.dof;
    samples += o.samples;
    sum += o.sum;
    below += o.below;
    above += o.above;
  }
  double perDof() const { return samples > 0 ? sum / (static_cast<double>(samples) * dof) : std::nan(""); }
  double fractionBelow() const { return samples > 0 ? static_cast<double>(below) / samples : std::nan(""); }
  double fractionAbove() const { return samples > 0 ? static_cast<double>(above) / samples : std::nan(""); }
};

}  // namespace dr
