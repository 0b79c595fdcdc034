// SPDX-License-Identifier: Apache-2.0
// One client's bounded queue (agents/view/outgoing_queue.hpp): message data
// beyond the budget is dropped and counted, control messages always queue.
#include "outgoing_queue.hpp"

#include <catch2/catch.hpp>
#include <memory>
#include <string>

using namespace shoal::view;

namespace {

OutgoingFrame Data(std::size_t payload_bytes) {
  return MessageDataFrame(7, 100, std::make_shared<const std::string>(payload_bytes, 'x'));
}

}  // namespace

TEST_CASE("outgoing queue: frames sized by header and payload", "[outgoing_queue]") {
  const auto d = Data(100);
  CHECK(d.binary);
  CHECK(d.droppable);
  CHECK(d.size() == 113);
  const auto t = TextFrame("{\"op\":\"status\"}");
  CHECK_FALSE(t.binary);
  CHECK_FALSE(t.droppable);
  CHECK(t.size() == 15);
}

TEST_CASE("outgoing queue: message data over the byte budget is dropped and counted",
          "[outgoing_queue]") {
  OutgoingQueue q({1000, 100});
  for (int i = 0; i < 8; ++i) CHECK(q.Push(Data(112)));  // 8 x 125 = 1000: exactly the budget
  CHECK(q.bytes() == 1000);
  CHECK_FALSE(q.Push(Data(0)));  // 13 more bytes
  CHECK(q.dropped() == 1);
  CHECK(q.size() == 8);
  // A control message always goes in.
  CHECK(q.Push(TextFrame(std::string(500, ' '))));
  CHECK(q.size() == 9);
  CHECK(q.bytes() == 1500);
  // Written frames free the budget.
  while (q.bytes() > 500) q.Pop();
  CHECK(q.Push(Data(112)));
  CHECK(q.dropped() == 1);
}

TEST_CASE("outgoing queue: the frame budget bounds many small messages", "[outgoing_queue]") {
  OutgoingQueue q({1 << 20, 3});
  CHECK(q.Push(Data(1)));
  CHECK(q.Push(Data(1)));
  CHECK(q.Push(Data(1)));
  CHECK_FALSE(q.Push(Data(1)));
  CHECK(q.dropped() == 1);
}

TEST_CASE("outgoing queue: a frame larger than the budget goes alone into an empty queue",
          "[outgoing_queue]") {
  OutgoingQueue q({100, 10});
  CHECK(q.Push(Data(1000)));
  CHECK_FALSE(q.Push(Data(1)));
  q.Pop();
  CHECK(q.empty());
  CHECK(q.bytes() == 0);
  CHECK(q.Push(Data(1)));
  q.Clear();
  CHECK(q.empty());
  CHECK(q.bytes() == 0);
  CHECK(q.dropped() == 1);  // Clear() forgets frames, not the count
}

TEST_CASE("outgoing queue: frames come out in order", "[outgoing_queue]") {
  OutgoingQueue q;
  q.Push(TextFrame("a"));
  q.Push(MessageDataFrame(1, 5, std::make_shared<const std::string>("b")));
  q.Push(TextFrame("c"));
  CHECK(*q.front().payload == "a");
  q.Pop();
  CHECK(*q.front().payload == "b");
  q.Pop();
  CHECK(*q.front().payload == "c");
}
