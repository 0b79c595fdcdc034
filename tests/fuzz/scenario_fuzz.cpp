// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the scenario loader on arbitrary bytes.
//
// Every input must either load or throw ScenarioError (a message naming the
// line and field). Anything else is a defect the fuzzer reports: a crash, a
// sanitizer finding (AddressSanitizer, UndefinedBehaviorSanitizer), a hang
// (-timeout), or another exception escaping (it aborts here).
//
//   deploy/fuzz.sh [SECONDS]     builds it with clang and runs it on a corpus
//                                seeded with deploy/scenarios and tests/fuzz/seeds
#include <cstddef>
#include <cstdint>
#include <string>

#include "scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const shoal::Scenario s = shoal::ParseScenario(text, "fuzz-input.yaml");
    (void)s.Steps();
  } catch (const shoal::ScenarioError&) {
    // The defined outcome for a bad file.
  }
  return 0;
}
