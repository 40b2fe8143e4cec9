// Chi-square quantiles for innovation gates and consistency checks, shared by the gate perception filter, the
// VIO estimator and the NEES accounting.
#pragma once
#include <algorithm>

namespace dr {

// The chi-square value exceeded with probability 0.001 at dof degrees of freedom (1..8; clamped).
inline double chi2Quantile999(int dof) {
  static constexpr double kQuantile[9] = {0.0, 10.828, 13.816, 16.266, 18.467, 20.515, 22.458, 24.322, 26.124};
  return kQuantile[std::clamp(dof, 1, 8)];
}

// The chi-square values below which 1 % and 99 % of the mass lies, at dof degrees of freedom (1..9; clamped).
inline double chi2Quantile01(int dof) {
  static constexpr double kQuantile[10] = {0.0, 1.57e-4, 0.0201, 0.115, 0.297, 0.554, 0.872, 1.239, 1.646, 2.088};
  return kQuantile[std::clamp(dof, 1, 9)];
}
inline double chi2Quantile99(int dof) {
  static constexpr double kQuantile[10] = {0.0, 6.635, 9.210, 11.345, 13.277, 15.086, 16.812, 18.475, 20.090, 21.666};
  return kQuantile[std::clamp(dof, 1, 9)];
}

}  // namespace dr
