// SPDX-License-Identifier: Apache-2.0
#include "control/formation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace shoal {
namespace {

std::string Format(const Vector2d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ")";
  return s.str();
}

}  // namespace

double SmoothStep5(double tau) {
  if (!(tau > 0.0)) return 0.0;  // also NaN
  if (tau >= 1.0) return 1.0;
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

double SmoothStep5Rate(double tau) {
  if (!(tau > 0.0) || tau >= 1.0) return 0.0;
  const double w = tau * (1.0 - tau);
  return 30.0 * w * w;
}

FormationSchedule::FormationSchedule(std::vector<Vector2d> initial,
                                     std::vector<FormationStage> stages)
    : initial_(std::move(initial)), stages_(std::move(stages)) {
  for (std::size_t k = 0; k < initial_.size(); ++k) {
    if (!initial_[k].allFinite())
      throw std::invalid_argument("FormationSchedule: initial[" + std::to_string(k) +
                                  "] = " + Format(initial_[k]) + ": must be finite");
  }
  for (std::size_t j = 0; j < stages_.size(); ++j) {
    const FormationStage& st = stages_[j];
    auto fail = [&](const char* field, const std::string& value, const std::string& rule) {
      std::string what = "FormationSchedule: stages[" + std::to_string(j) + "].";
      what.append(field).append(" = ").append(value).append(": ").append(rule);
      throw std::invalid_argument(what);
    };
    auto num = [](double x) {
      std::ostringstream s;
      s << x;
      return s.str();
    };
    if (!std::isfinite(st.at_s)) fail("at_s", num(st.at_s), "must be finite");
    if (!std::isfinite(st.duration_s) || st.duration_s < 0.0)
      fail("duration_s", num(st.duration_s), "must be finite and >= 0");
    if (!std::isfinite(st.at_s + st.duration_s))
      fail("duration_s", num(st.duration_s), "at_s + duration_s must be finite");
    if (j > 0) {
      const FormationStage& prev = stages_[j - 1];
      const double prev_end = prev.at_s + prev.duration_s;
      if (!(st.at_s >= prev_end))
        fail("at_s", num(st.at_s),
             "must be >= the end of stages[" + std::to_string(j - 1) + "] (" + num(prev_end) +
                 " s)");
    }
    if (st.offsets.size() != initial_.size())
      fail("offsets", std::to_string(st.offsets.size()) + " entries",
           "must have " + std::to_string(initial_.size()) + " (one per vehicle, as initial)");
    for (std::size_t k = 0; k < st.offsets.size(); ++k) {
      if (!st.offsets[k].allFinite())
        fail("offsets", "[" + std::to_string(k) + "] " + Format(st.offsets[k]), "must be finite");
    }
  }
}

int FormationSchedule::StageAt(double t_s) const {
  const auto it = std::upper_bound(stages_.begin(), stages_.end(), t_s,
                                   [](double t, const FormationStage& st) { return t < st.at_s; });
  return static_cast<int>(it - stages_.begin()) - 1;
}

Vector2d FormationSchedule::Offset(int k, double t_s) const {
  if (k < 0 || k >= size() || !std::isfinite(t_s)) return Vector2d::Zero();
  const auto uk = static_cast<std::size_t>(k);
  const int j = StageAt(t_s);
  if (j < 0) return initial_[uk];
  const FormationStage& st = stages_[static_cast<std::size_t>(j)];
  if (t_s < st.at_s + st.duration_s) {
    const Vector2d& prev =
        j == 0 ? initial_[uk] : stages_[static_cast<std::size_t>(j - 1)].offsets[uk];
    const double s = SmoothStep5((t_s - st.at_s) / st.duration_s);
    return prev + s * (st.offsets[uk] - prev);
  }
  return st.offsets[uk];
}

Vector2d FormationSchedule::Rate(int k, double t_s) const {
  if (k < 0 || k >= size() || !std::isfinite(t_s)) return Vector2d::Zero();
  const auto uk = static_cast<std::size_t>(k);
  const int j = StageAt(t_s);
  if (j < 0) return Vector2d::Zero();
  const FormationStage& st = stages_[static_cast<std::size_t>(j)];
  if (!(t_s < st.at_s + st.duration_s)) return Vector2d::Zero();
  const Vector2d& prev =
      j == 0 ? initial_[uk] : stages_[static_cast<std::size_t>(j - 1)].offsets[uk];
  const double ds_dt = SmoothStep5Rate((t_s - st.at_s) / st.duration_s) / st.duration_s;
  return ds_dt * (st.offsets[uk] - prev);
}

bool FormationSchedule::InTransition(double t_s) const {
  if (!std::isfinite(t_s)) return false;
  const int j = StageAt(t_s);
  if (j < 0) return false;
  const FormationStage& st = stages_[static_cast<std::size_t>(j)];
  return t_s < st.at_s + st.duration_s;
}

double FormationSchedule::LastChangeEnd(double t_s) const {
  constexpr double kNever = -std::numeric_limits<double>::infinity();
  if (!std::isfinite(t_s)) return kNever;
  // Ends are non-decreasing (validated), so the ended stages are a prefix.
  const auto it = std::partition_point(stages_.begin(), stages_.end(), [t_s](const auto& st) {
    return st.at_s + st.duration_s <= t_s;
  });
  if (it == stages_.begin()) return kNever;
  const FormationStage& last = *(it - 1);
  return last.at_s + last.duration_s;
}

const std::vector<Vector2d>& FormationSchedule::TargetAt(double t_s) const {
  if (!std::isfinite(t_s)) return initial_;
  const int j = StageAt(t_s);
  return j < 0 ? initial_ : stages_[static_cast<std::size_t>(j)].offsets;
}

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

double LateralExtent(std::span<const Vector2d> offsets, double axis_psi) {
  if (!std::isfinite(axis_psi)) return std::numeric_limits<double>::quiet_NaN();
  const Vector2d normal_n(-std::sin(axis_psi), std::cos(axis_psi));
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (const Vector2d& d : offsets) {
    if (!d.allFinite()) return std::numeric_limits<double>::quiet_NaN();
    const double y = d.dot(normal_n);
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  return offsets.size() < 2 ? 0.0 : hi - lo;
}

double PassageFitScale(std::span<const Vector2d> offsets, double axis_psi, double width_h,
                       double delta) {
  constexpr double kFlat = 1e-9;  // m: a shape this thin across the axis always fits
  const double extent = LateralExtent(offsets, axis_psi);
  const double allowed = width_h - delta;
  if (!std::isfinite(extent) || !std::isfinite(allowed) || extent <= kFlat) return 1.0;
  if (allowed <= 0.0) return kMinPassageScale;
  return std::clamp(allowed / extent, kMinPassageScale, 1.0);
}

}  // namespace shoal
