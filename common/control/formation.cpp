#include "control/formation.hpp"

#include <cmath>

namespace shoal {

double MaxPairwiseDistance(std::span<const Vector2d> offsets) {
  double m = 0.0;
  for (size_t i = 0; i < offsets.size(); ++i)
    for (size_t j = i + 1; j < offsets.size(); ++j)
      m = std::max(m, (offsets[i] - offsets[j]).norm());
  return m;
}

double PassageScale(std::span<const Vector2d> offsets, double width_h, double delta) {
  const double allowed = width_h - delta;
  const double widest = MaxPairwiseDistance(offsets);
  if (!(allowed > 0.0) || !(widest > 0.0) || !std::isfinite(allowed)) return 1.0;
  return std::min(1.0, allowed / widest);
}

}  // namespace shoal
