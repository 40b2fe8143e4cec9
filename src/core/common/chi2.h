// Chi-square quantiles for innovation gates, shared by the gate perception filter and the VIO estimator.
#pragma once
#include <algorithm>

namespace dr {

// The chi-square value exceeded with probability 0.001 at dof degrees of freedom (1..8; clamped).
inline double chi2Quantile999(int dof) {
  static constexpr double kQuantile[9] = {0.0, 10.828, 13.816, 16.266, 18.467, 20.515, 22.458, 24.322, 26.124};
  return kQuantile[std::clamp(dof, 1, 8)];
}

}  // namespace dr
