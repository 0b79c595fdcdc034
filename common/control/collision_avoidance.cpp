// SPDX-License-Identifier: Apache-2.0
#include "control/collision_avoidance.hpp"

namespace shoal {

double RepulsionPotential(double d, double d_in, double d_out, double sigma, int intervals) {
  if (d >= d_out) return 0.0;
  if (intervals % 2) ++intervals;
  const double a = d_out, b = d;
  const double h = (b - a) / intervals;
  double sum = RepulsionPhi(a, d_in, d_out, sigma) + RepulsionPhi(b, d_in, d_out, sigma);
  for (int k = 1; k < intervals; ++k) {
    sum += (k % 2 ? 4.0 : 2.0) * RepulsionPhi(a + k * h, d_in, d_out, sigma);
  }
  return sum * h / 3.0;
}

}  // namespace shoal
