// SPDX-License-Identifier: Apache-2.0
#pragma once
// Builds one drone's on-board configuration from a scenario: what the drone
// is told before the dive (its id, whom it senses, the formation, the gains,
// the leader's mission plan). Nothing about the truth of other vehicles.

#include "control/onboard_controller.hpp"
#include "scenario/scenario.hpp"

namespace shoal {

/// Throws std::out_of_range for an id that is not in the scenario.
OnboardConfig MakeOnboardConfig(const Scenario& s, int id);

}  // namespace shoal
