// SPDX-License-Identifier: Apache-2.0
#include "control/own_state_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace shoal {

void OwnModel::Validate() const {
  auto check = [](const char* name, const Vector3d& v, bool positive) {
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(v[k]) && (positive ? v[k] > 0.0 : v[k] >= 0.0)) continue;
      std::ostringstream m;
      m << "own-state model: " << name << "[" << k << "] = " << v[k] << " must be "
        << (positive ? "positive" : "non-negative") << " and finite";
      throw std::invalid_argument(m.str());
    }
  };
  check("mass_diag", mass_diag, true);
  check("damping_linear", damping_linear, false);
  check("damping_quadratic", damping_quadratic, false);
  check("tau_max", tau_max, true);
}

OwnStatePredictor::OwnStatePredictor(const OwnModel& model) : model_((model.Validate(), model)) {}

void OwnStatePredictor::Record(double t_s, const Vector3d& tau) noexcept {
  if (!std::isfinite(t_s)) return;
  // The plant applies no thrust on a non-finite axis, and the rest as given.
  const Vector3d applied = tau.unaryExpr([](double x) { return std::isfinite(x) ? x : 0.0; });
  // Time runs forward; a command at or before the newest replaces it (a
  // step computed twice), unless it is older than the one before: then it
  // would break the order, and is ignored.
  if (count_ > 0) {
    Command& last = hist_[static_cast<std::size_t>((head_ + kHistory - 1) % kHistory)];
    if (t_s <= last.t) {
      if (count_ > 1 && t_s < hist_[static_cast<std::size_t>((head_ + kHistory - 2) % kHistory)].t)
        return;
      last.t = t_s;
      last.tau = applied;
      return;
    }
  }
  hist_[static_cast<std::size_t>(head_)] = {t_s, applied};
  head_ = (head_ + 1) % kHistory;
  wrapped_ = wrapped_ || count_ == kHistory;
  count_ = std::min(count_ + 1, kHistory);
}

void OwnStatePredictor::Withhold() noexcept {
  if (count_ > 0) hist_[static_cast<std::size_t>((head_ + kHistory - 1) % kHistory)].tau.setZero();
}

void OwnStatePredictor::Reset() noexcept {
  head_ = count_ = 0;
  wrapped_ = false;
}

bool OwnStatePredictor::Predict(double t0, double psi0, const Vector3d& nu0, double t1, double& psi,
                                Vector3d& nu) const noexcept {
  psi = psi0;
  nu = nu0;
  if (!std::isfinite(t0) || !std::isfinite(t1) || !std::isfinite(psi0) || !nu0.allFinite() ||
      !(t1 > t0)) {
    return false;
  }
  constexpr double kSlack = 1e-9;
  auto at = [this](int p) -> const Command& {
    return hist_[static_cast<std::size_t>((head_ - count_ + p + 2 * kHistory) % kHistory)];
  };
  // The command in force at t0: the newest at or before it (−1: none yet).
  // Before the oldest kept one, when older ones were dropped, the oldest kept
  // stands in for them (the best guess left; zero thrust would be wrong).
  int p = count_ - 1;
  while (p >= 0 && at(p).t > t0 + kSlack) --p;
  const bool guess_oldest = p < 0 && wrapped_;
  double t = t0;
  while (t < t1 - kSlack) {
    const Vector3d tau = p >= 0 ? at(p).tau : guess_oldest ? at(0).tau : Vector3d::Zero();
    const double end = p + 1 < count_ ? std::min(at(p + 1).t, t1) : t1;
    const double h = end - t;
    if (h > 0.0) {
      for (int k = 0; k < 3; ++k) {
        const double m = model_.mass_diag[k];
        const double d = model_.damping_linear[k] + model_.damping_quadratic[k] * std::abs(nu[k]);
        const double f = std::clamp(tau[k], -model_.tau_max[k], model_.tau_max[k]);
        double next = 0.0, integral = 0.0;
        if (d < 1e-12) {
          next = nu[k] + f / m * h;
          integral = nu[k] * h + 0.5 * f / m * h * h;
        } else {
          const double a = d / m, ss = f / d, decay = std::exp(-a * h);
          next = ss + (nu[k] - ss) * decay;
          integral = ss * h + (nu[k] - ss) * (1.0 - decay) / a;
        }
        if (k == 2) psi += integral;
        nu[k] = next;
      }
    }
    t = end;
    ++p;
  }
  psi = WrapAngle(psi);
  return true;
}

}  // namespace shoal
