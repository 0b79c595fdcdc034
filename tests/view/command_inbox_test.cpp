// SPDX-License-Identifier: Apache-2.0
// The callers' inbox of the server (agents/view/command_inbox.hpp): one
// wake-up per sleep, everything taken in order, publishes refused beyond the
// budget, pushes from several threads.
#include "command_inbox.hpp"

#include <catch2/catch.hpp>
#include <memory>
#include <string>
#include <thread>
#include <variant>
#include <vector>

using namespace shoal::view;

namespace {

Command Message(std::uint64_t t, std::size_t bytes = 10) {
  return PublishCommand{1, t, std::make_shared<const std::string>(bytes, 'x')};
}

}  // namespace

TEST_CASE("command inbox: only the push that finds the consumer asleep wakes it",
          "[command_inbox]") {
  CommandInbox inbox;
  CHECK(inbox.Push(AdvertiseCommand{1, {}}).wake);
  CHECK_FALSE(inbox.Push(Message(1)).wake);
  std::vector<Command> batch;
  inbox.Take(batch);
  REQUIRE(batch.size() == 2);
  CHECK(std::holds_alternative<AdvertiseCommand>(batch[0]));
  CHECK(std::get<PublishCommand>(batch[1]).log_time_ns == 1);
  // Still awake (polling): no wake-up needed.
  CHECK_FALSE(inbox.Push(Message(2)).wake);
  CHECK_FALSE(inbox.Sleep());  // something is waiting: take it first
  inbox.Take(batch);
  REQUIRE(batch.size() == 1);
  CHECK(inbox.Sleep());
  CHECK(inbox.Push(UnadvertiseCommand{1}).wake);
  inbox.Take(batch);
  inbox.Take(batch);
  CHECK(batch.empty());
}

TEST_CASE("command inbox: publishes beyond the byte budget are refused, channel changes not",
          "[command_inbox]") {
  CommandInbox inbox(100);
  CHECK(inbox.Push(Message(0, 1000)).accepted);  // an empty inbox takes any message
  CHECK_FALSE(inbox.Push(Message(1, 1)).accepted);
  CHECK(inbox.Push(AdvertiseCommand{2, {}}).accepted);
  CHECK(inbox.Push(UnadvertiseCommand{2}).accepted);
  std::vector<Command> batch;
  inbox.Take(batch);
  CHECK(batch.size() == 3);
  CHECK(inbox.Push(Message(2, 60)).accepted);
  CHECK(inbox.Push(Message(3, 40)).accepted);  // exactly the budget
  CHECK_FALSE(inbox.Push(Message(4, 1)).accepted);
}

TEST_CASE("command inbox: pushes from several threads all arrive, each thread's in order",
          "[command_inbox]") {
  CommandInbox inbox;
  constexpr int kThreads = 4;
  constexpr std::uint64_t kEach = 20000;
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&inbox, i] {
      for (std::uint64_t k = 0; k < kEach; ++k) {
        inbox.Push(PublishCommand{static_cast<std::uint32_t>(i), k, nullptr});
      }
    });
  }
  std::vector<std::uint64_t> next(kThreads, 0);
  std::vector<Command> batch;
  std::uint64_t total = 0;
  bool ordered = true;
  while (total < kThreads * kEach) {
    inbox.Take(batch);
    for (const Command& c : batch) {
      const auto& p = std::get<PublishCommand>(c);
      ordered = ordered && p.log_time_ns == next[p.channel]++;
    }
    total += batch.size();
  }
  for (auto& t : threads) t.join();
  CHECK(ordered);
  CHECK(total == kThreads * kEach);
}
