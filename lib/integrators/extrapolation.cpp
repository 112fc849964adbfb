#include "integrators/extrapolation.hpp"

#include <utility>

namespace sprat {

void ExtrapolatedMidpoint::advance(std::span<double> y, double H, const Rhs& rhs) {
  const std::size_t m = y.size();
  z0_.resize(m), z1_.resize(m), f_.resize(m);
  for (std::size_t k = 0; k < kSubsteps.size(); ++k) {
    // The modified midpoint rule with n substeps into table_[k].
    const int n = kSubsteps[k];
    const double h = H / n;
    std::copy(y.begin(), y.end(), z0_.begin());
    rhs(z0_, f_);
    for (std::size_t i = 0; i < m; ++i) z1_[i] = z0_[i] + h * f_[i];
    for (int s = 1; s < n; ++s) {
      rhs(z1_, f_);
      for (std::size_t i = 0; i < m; ++i) z0_[i] += 2.0 * h * f_[i];
      std::swap(z0_, z1_);
    }
    rhs(z1_, f_);
    std::vector<double>& t = table_[k];
    t.resize(m);
    for (std::size_t i = 0; i < m; ++i) t[i] = 0.5 * (z0_[i] + z1_[i] + h * f_[i]);
    // Neville: table_[j] becomes the value extrapolated over substeps n_j .. n_k.
    for (std::size_t j = k; j-- > 0;) {
      const double ratio = static_cast<double>(kSubsteps[k]) / kSubsteps[j];
      const double inv = 1.0 / (ratio * ratio - 1.0);
      std::vector<double>& lower = table_[j];
      const std::vector<double>& higher = table_[j + 1];
      for (std::size_t i = 0; i < m; ++i) lower[i] = higher[i] + (higher[i] - lower[i]) * inv;
    }
  }
  std::copy(table_[0].begin(), table_[0].end(), y.begin());
}

}  // namespace sprat
