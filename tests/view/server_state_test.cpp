// SPDX-License-Identifier: Apache-2.0
// The server's state without sockets (agents/view/server_state.hpp): what
// each client is sent on connecting, on channel changes, on publishing and
// in answer to its frames; drops for a full queue; violations.
#include "server_state.hpp"

#include <catch2/catch.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

using namespace shoal::view;
using nlohmann::json;

namespace {

/// Takes every frame queued for `client`: text as JSON, binary as
/// {"sub": id, "time": t, "payload": "..."}.
std::vector<json> Drain(ServerState& state, std::uint64_t client) {
  std::vector<json> out;
  OutgoingQueue* q = state.queue(client);
  REQUIRE(q != nullptr);
  while (!q->empty()) {
    const OutgoingFrame& f = q->front();
    if (!f.binary) {
      out.push_back(json::parse(*f.payload));
    } else {
      REQUIRE(f.header_size == kMessageDataHeaderSize);
      REQUIRE(f.header[0] == kOpMessageData);
      std::uint32_t sub = 0;
      std::uint64_t t = 0;
      for (int i = 3; i >= 0; --i)
        sub = (sub << 8) | std::to_integer<std::uint32_t>(f.header[1 + i]);
      for (int i = 7; i >= 0; --i) t = (t << 8) | std::to_integer<std::uint64_t>(f.header[5 + i]);
      out.push_back({{"sub", sub}, {"time", t}, {"payload", *f.payload}});
    }
    q->Pop();
  }
  return out;
}

std::shared_ptr<const std::string> Payload(const std::string& s) {
  return std::make_shared<const std::string>(s);
}

ChannelSpec Spec(const std::string& topic, bool latched = false) {
  return {topic, "json", "T", "{}", "jsonschema", latched};
}

std::string Subscribe(std::uint32_t id, std::uint32_t channel) {
  return json{{"op", "subscribe"}, {"subscriptions", {{{"id", id}, {"channelId", channel}}}}}
      .dump();
}

}  // namespace

TEST_CASE("server state: a client gets serverInfo, then one advertise of every channel",
          "[server_state]") {
  ServerState state("shoal-view", "42", {});
  state.Connect(1, "127.0.0.1:5000");
  auto first = Drain(state, 1);
  REQUIRE(first.size() == 2);
  CHECK(first[0]["op"] == "serverInfo");
  CHECK(first[0]["name"] == "shoal-view");
  CHECK(first[0]["sessionId"] == "42");
  CHECK(first[1] == json::parse(R"({"op":"advertise","channels":[]})"));
  state.Advertise(1, Spec("/a"));
  state.Advertise(2, Spec("/b"));
  state.Connect(2, "127.0.0.1:5001");
  auto second = Drain(state, 2);
  REQUIRE(second.size() == 2);
  REQUIRE(second[1]["channels"].size() == 2);
  CHECK(second[1]["channels"][0]["topic"] == "/a");
  CHECK(second[1]["channels"][1]["id"] == 2);
  // The first client was told of each channel as it came.
  auto later = Drain(state, 1);
  REQUIRE(later.size() == 2);
  CHECK(later[0]["channels"][0]["topic"] == "/a");
  CHECK(later[1]["channels"][0]["topic"] == "/b");
}

TEST_CASE("server state: messages go to subscribers under their own subscription ids",
          "[server_state]") {
  ServerState state("s", "1", {});
  state.Advertise(7, Spec("/a"));
  state.Advertise(8, Spec("/b"));
  for (std::uint64_t c : {1, 2, 3}) state.Connect(c, "peer");
  CHECK_FALSE(state.Receive(1, false, Subscribe(0, 7)));
  CHECK_FALSE(state.Receive(2, false, Subscribe(5, 7)));
  CHECK_FALSE(state.Receive(3, false, Subscribe(0, 8)));
  for (std::uint64_t c : {1, 2, 3}) Drain(state, c);
  const auto payload = Payload(R"({"seq":1})");
  state.Publish(7, 123, payload);
  state.Publish(99, 124, payload);  // unknown channel: ignored
  const auto one = Drain(state, 1);
  REQUIRE(one.size() == 1);
  CHECK(one[0] == json({{"sub", 0}, {"time", 123}, {"payload", R"({"seq":1})"}}));
  const auto two = Drain(state, 2);
  REQUIRE(two.size() == 1);
  CHECK(two[0]["sub"] == 5);
  CHECK(Drain(state, 3).empty());  // subscribed to /b only
  // Unsubscribed: no more.
  CHECK_FALSE(state.Receive(2, false, R"({"op":"unsubscribe","subscriptionIds":[5]})"));
  state.Publish(7, 125, payload);
  CHECK(Drain(state, 2).empty());
  CHECK(Drain(state, 1).size() == 1);
}

TEST_CASE("server state: a refused subscribe or unsubscribe gets a status, the client stays",
          "[server_state]") {
  ServerState state("s", "1", {});
  state.Advertise(1, Spec("/a"));
  state.Connect(1, "peer");
  Drain(state, 1);
  CHECK_FALSE(state.Receive(1, false, Subscribe(0, 9)));
  CHECK_FALSE(state.Receive(1, false, Subscribe(0, 1)));
  CHECK_FALSE(state.Receive(1, false, Subscribe(0, 1)));  // the same id again
  CHECK_FALSE(state.Receive(1, false, R"({"op":"unsubscribe","subscriptionIds":[3]})"));
  const auto got = Drain(state, 1);
  REQUIRE(got.size() == 3);
  CHECK(got[0] ==
        json({{"op", "status"}, {"level", 2}, {"message", "subscription 0: unknown channel 9"}}));
  CHECK(got[1]["level"] == 2);
  CHECK(got[1]["message"] == "subscription 0: id already in use (channel 1)");
  CHECK(got[2]["level"] == 1);
  CHECK(got[2]["message"] == "unsubscribe: no subscription 3");
  REQUIRE(state.clients().size() == 1);
  CHECK(state.clients()[0].subscriptions == 1);
}

TEST_CASE("server state: a latched channel's last message goes to each new subscriber",
          "[server_state]") {
  ServerState state("s", "1", {});
  state.Advertise(1, Spec("/scene", true));
  state.Advertise(2, Spec("/frame"));
  state.Publish(1, 10, Payload("scene v1"));
  state.Publish(1, 20, Payload("scene v2"));
  state.Publish(2, 30, Payload("frame"));  // not latched: gone
  state.Connect(1, "peer");
  Drain(state, 1);
  CHECK_FALSE(state.Receive(1, false, Subscribe(4, 1)));
  CHECK_FALSE(state.Receive(1, false, Subscribe(5, 2)));
  const auto got = Drain(state, 1);
  REQUIRE(got.size() == 1);
  CHECK(got[0] == json({{"sub", 4}, {"time", 20}, {"payload", "scene v2"}}));
}

TEST_CASE("server state: unadvertise tells every client and ends the subscriptions",
          "[server_state]") {
  ServerState state("s", "1", {});
  state.Advertise(1, Spec("/a"));
  state.Connect(1, "peer");
  CHECK_FALSE(state.Receive(1, false, Subscribe(0, 1)));
  Drain(state, 1);
  state.Unadvertise(1);
  state.Unadvertise(1);  // unknown now: ignored
  const auto got = Drain(state, 1);
  REQUIRE(got.size() == 1);
  CHECK(got[0] == json::parse(R"({"op":"unadvertise","channelIds":[1]})"));
  CHECK(state.clients()[0].subscriptions == 0);
  state.Publish(1, 5, Payload("x"));
  CHECK(Drain(state, 1).empty());
}

TEST_CASE("server state: a full queue drops that client's messages only, counted",
          "[server_state]") {
  const auto setup = [](ServerState& state) {
    state.Advertise(1, Spec("/a"));
    state.Connect(1, "slow");
    state.Connect(2, "fast");
    CHECK_FALSE(state.Receive(1, false, Subscribe(0, 1)));
    CHECK_FALSE(state.Receive(2, false, Subscribe(0, 1)));
  };
  ServerState measure("s", "1", {});
  setup(measure);
  const std::size_t greeting = measure.queue(1)->bytes();
  // Room for the greeting and 3 messages of 100 bytes (113 with the header).
  ServerState state("s", "1", {greeting + 3 * 113, 100});
  setup(state);
  Drain(state, 2);
  const auto payload = Payload(std::string(100, 'x'));
  for (int i = 0; i < 10; ++i) {
    state.Publish(1, static_cast<std::uint64_t>(i), payload);
    Drain(state, 2);  // the fast client keeps up
  }
  const auto stats = state.clients();
  REQUIRE(stats.size() == 2);
  CHECK(stats[0].queued_frames == 2 + 3);
  CHECK(stats[0].dropped == 7);
  CHECK(stats[1].dropped == 0);
  CHECK(stats[1].sent == 10);
  CHECK(state.dropped() == 7);
  // Control messages still reach the slow client.
  state.Advertise(2, Spec("/b"));
  CHECK(state.queue(1)->size() == 6);
}

TEST_CASE("server state: malformed and binary frames are violations, unknown clients ignored",
          "[server_state]") {
  ServerState state("s", "1", {});
  state.Connect(1, "peer");
  const auto garbage = state.Receive(1, false, "garbage");
  REQUIRE(garbage);
  CHECK(garbage->close_code == kCloseProtocolError);
  const auto binary = state.Receive(1, true, "\x01\x00\x00\x00\x00");
  REQUIRE(binary);
  CHECK(binary->close_code == kCloseUnsupportedData);
  CHECK_FALSE(state.Receive(9, false, "garbage"));
  state.Disconnect(1);
  CHECK(state.queue(1) == nullptr);
  CHECK(state.clients().empty());
  CHECK_FALSE(state.Receive(1, false, "garbage"));
}
