// SPDX-License-Identifier: Apache-2.0
#include "control/leadership.hpp"

#include <algorithm>

namespace shoal {

int ActiveLeader(int leader, std::span<const int> successors, std::span<const int> lost) {
  auto is_lost = [&](int id) { return std::find(lost.begin(), lost.end(), id) != lost.end(); };
  if (!is_lost(leader)) return leader;
  for (int id : successors)
    if (!is_lost(id)) return id;
  return 0;
}

}  // namespace shoal
