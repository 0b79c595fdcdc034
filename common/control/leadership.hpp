// SPDX-License-Identifier: Apache-2.0
#pragma once
// Leader succession (beyond the paper, whose leader never fails): who leads
// when vehicles are lost. Every drone, the plant and the supervisor apply the
// same rule to the same lost roster, so they agree on the one leading
// without a message of their own; the positioning fix and the reference
// (Assumption 2) move with the role.

#include <span>

namespace shoal {

/// Who leads when the vehicles in `lost` are gone: `leader` if it is not
/// lost, else the first of `successors` not lost; 0 when none is left.
int ActiveLeader(int leader, std::span<const int> successors, std::span<const int> lost);

}  // namespace shoal
