// SPDX-License-Identifier: Apache-2.0
// The Foxglove WebSocket protocol as shoal-view speaks it
// (agents/view/foxglove_protocol.hpp): the client ops parsed or refused with
// the close code and reason, the server's messages, the messageData header,
// one client's subscriptions.
#include "foxglove_protocol.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

using namespace shoal::view;
using nlohmann::json;

namespace {

/// The violation ParseClientText reports for `text` (fails on an op).
ProtocolViolation ViolationOf(const std::string& text) {
  const ClientOp op = ParseClientText(text);
  const auto* v = std::get_if<ProtocolViolation>(&op);
  if (v == nullptr) FAIL("no violation for " << text);
  CHECK(v->reason.size() <= kMaxCloseReason);
  return *v;
}

}  // namespace

TEST_CASE("protocol: subscribe and unsubscribe are parsed", "[foxglove_protocol]") {
  const ClientOp s = ParseClientText(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":4294967295,"channelId":5}]})");
  const auto& sub = std::get<SubscribeOp>(s);
  REQUIRE(sub.subscriptions.size() == 2);
  CHECK(sub.subscriptions[0].id == 0);
  CHECK(sub.subscriptions[0].channel_id == 3);
  CHECK(sub.subscriptions[1].id == 4294967295U);
  CHECK(sub.subscriptions[1].channel_id == 5);
  // Unknown fields are ignored (later versions of the spec may add some).
  const ClientOp u = ParseClientText(R"({"op":"unsubscribe","subscriptionIds":[0,1],"x":true})");
  CHECK(std::get<UnsubscribeOp>(u).subscription_ids == std::vector<std::uint32_t>{0, 1});
  CHECK(std::get<SubscribeOp>(ParseClientText(R"({"op":"subscribe","subscriptions":[]})"))
            .subscriptions.empty());
}

TEST_CASE("protocol: text that is not a JSON object with an op is a protocol error",
          "[foxglove_protocol]") {
  const auto garbage = ViolationOf("hello {");
  CHECK(garbage.close_code == kCloseProtocolError);
  CHECK(garbage.reason == "text frame is not JSON (at byte 1)");
  CHECK(ViolationOf("").close_code == kCloseProtocolError);
  CHECK(ViolationOf("[1,2]").reason == "message is not a JSON object");
  CHECK(ViolationOf(R"({"subscriptions":[]})").reason == "message has no string field \"op\"");
  CHECK(ViolationOf(R"({"op":3})").reason == "message has no string field \"op\"");
  const auto unknown = ViolationOf(R"({"op":"fly"})");
  CHECK(unknown.close_code == kCloseProtocolError);
  CHECK(unknown.reason == "unknown op \"fly\"");
  // A long or non-ASCII op is quoted short and in ASCII.
  const auto odd = ViolationOf(R"({"op":")" + std::string(300, 'x') + "\u00e9\"}");
  CHECK(odd.reason.size() < 80);
  const auto accented = ViolationOf("{\"op\":\"\xc3\xa9t\xc3\xa9\"}");
  CHECK(accented.reason == "unknown op \"\\u00e9t\\u00e9\"");
}

TEST_CASE("protocol: fields of the wrong type are a protocol error naming the field",
          "[foxglove_protocol]") {
  CHECK(ViolationOf(R"({"op":"subscribe"})").reason ==
        "subscribe: \"subscriptions\" is not an array");
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":{"id":1}})").close_code ==
        kCloseProtocolError);
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},2]})").reason ==
        "subscribe: subscriptions[1] is not an object");
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":[{"channelId":1}]})").reason ==
        "subscribe: subscriptions[0].id is not a uint32");
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":"1"}]})").reason ==
        "subscribe: subscriptions[0].channelId is not a uint32");
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})").reason ==
        "subscribe: subscriptions[0].id is not a uint32");
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})").reason ==
        "subscribe: subscriptions[0].id is not a uint32");
  CHECK(ViolationOf(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})")
            .reason == "subscribe: subscriptions[0].id is not a uint32");
  CHECK(ViolationOf(R"({"op":"unsubscribe","subscriptionIds":7})").reason ==
        "unsubscribe: \"subscriptionIds\" is not an array");
  CHECK(ViolationOf(R"({"op":"unsubscribe","subscriptionIds":[1,"2"]})").reason ==
        "unsubscribe: subscriptionIds[1] is not a uint32");
}

TEST_CASE("protocol: ops that need a capability, and binary frames, are unsupported data",
          "[foxglove_protocol]") {
  for (const char* op : {"advertise", "unadvertise", "getParameters", "setParameters",
                         "subscribeParameterUpdates", "unsubscribeParameterUpdates",
                         "subscribeConnectionGraph", "unsubscribeConnectionGraph", "fetchAsset"}) {
    const auto v = ViolationOf(json{{"op", op}}.dump());
    CHECK(v.close_code == kCloseUnsupportedData);
    CHECK(v.reason == "op \"" + std::string(op) + "\" is not supported (no capabilities)");
  }
  const auto binary = BinaryFrameViolation();
  CHECK(binary.close_code == kCloseUnsupportedData);
  CHECK(binary.reason == "binary messages are not supported (no clientPublish capability)");
  CHECK(binary.reason.size() <= kMaxCloseReason);
}

TEST_CASE("protocol: the subprotocol is found in the client's list", "[foxglove_protocol]") {
  CHECK(OffersSubprotocol("foxglove.websocket.v1"));
  CHECK(OffersSubprotocol("chat, foxglove.websocket.v1"));
  CHECK(OffersSubprotocol(" foxglove.websocket.v1 ,chat"));
  CHECK_FALSE(OffersSubprotocol(""));
  CHECK_FALSE(OffersSubprotocol("chat"));
  CHECK_FALSE(OffersSubprotocol("foxglove.websocket.v2"));
  CHECK_FALSE(OffersSubprotocol("foxglove.websocket.v1x"));
  CHECK_FALSE(OffersSubprotocol(", ,"));
}

TEST_CASE("protocol: serverInfo, advertise, unadvertise and status as the spec has them",
          "[foxglove_protocol]") {
  const auto info = json::parse(ServerInfoJson("shoal-view", "1234"));
  CHECK(info == json::parse(R"({"op":"serverInfo","name":"shoal-view","capabilities":[],
      "supportedEncodings":[],"metadata":{},"sessionId":"1234"})"));
  const std::vector<Channel> channels = {
      {1, {"/shoal/GroundTruth", "cdr", "shoal::GroundTruth", "module shoal {};", "omgidl"}},
      {2, {"/plain", "json", "Plain", "", ""}}};
  const auto adv = json::parse(AdvertiseJson(channels));
  CHECK(adv == json::parse(R"({"op":"advertise","channels":[
      {"id":1,"topic":"/shoal/GroundTruth","encoding":"cdr","schemaName":"shoal::GroundTruth",
       "schema":"module shoal {};","schemaEncoding":"omgidl"},
      {"id":2,"topic":"/plain","encoding":"json","schemaName":"Plain","schema":""}]})"));
  CHECK(json::parse(AdvertiseJson({})) == json::parse(R"({"op":"advertise","channels":[]})"));
  const std::vector<std::uint32_t> gone = {3, 4};
  CHECK(json::parse(UnadvertiseJson(gone)) ==
        json::parse(R"({"op":"unadvertise","channelIds":[3,4]})"));
  CHECK(json::parse(StatusJson(StatusLevel::kError, "no channel 9")) ==
        json::parse(R"({"op":"status","level":2,"message":"no channel 9"})"));
  // The op comes first, for a human reading the wire.
  CHECK(StatusJson(StatusLevel::kInfo, "x").rfind(R"({"op":"status")", 0) == 0);
  // Bytes that are not UTF-8 are replaced, not thrown on.
  const Channel bad{7, {"/bad\xff", "json", "X", "", ""}};
  CHECK(json::parse(AdvertiseJson(std::span(&bad, 1)))["channels"][0]["topic"] ==
        "/bad\xef\xbf\xbd");
}

TEST_CASE("protocol: the messageData header is opcode, subscription and time, little-endian",
          "[foxglove_protocol]") {
  const auto h = EncodeMessageDataHeader(0x04030201U, 0x0c0b0a0908070605ULL);
  const std::vector<int> want = {1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  std::vector<int> got;
  for (const std::byte b : h) got.push_back(std::to_integer<int>(b));
  CHECK(got == want);
}

TEST_CASE("protocol: a client's subscriptions, one per channel, ids unique",
          "[foxglove_protocol]") {
  ClientSubscriptions subs;
  CHECK_FALSE(subs.Add({0, 3}, true));
  CHECK(subs.Of(3) == 0U);
  CHECK(subs.Add({1, 9}, false) == std::optional<std::string>("subscription 1: unknown channel 9"));
  CHECK(subs.Add({0, 4}, true) ==
        std::optional<std::string>("subscription 0: id already in use (channel 3)"));
  CHECK(subs.Add({5, 3}, true) ==
        std::optional<std::string>("subscription 5: channel 3 already subscribed as 0"));
  CHECK(subs.size() == 1);
  CHECK_FALSE(subs.Add({1, 4}, true));
  CHECK(subs.Remove(7) == std::optional<std::string>("unsubscribe: no subscription 7"));
  CHECK_FALSE(subs.Remove(0));
  CHECK_FALSE(subs.Of(3));
  CHECK_FALSE(subs.Add({0, 3}, true));  // the id is free again
  subs.DropChannel(4);                  // unadvertised
  CHECK_FALSE(subs.Of(4));
  CHECK(subs.Remove(1).has_value());
  CHECK(subs.size() == 1);
}
