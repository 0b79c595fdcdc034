// SPDX-License-Identifier: Apache-2.0
// The --listen parser (agents/view/listen_address.hpp): what it accepts, and
// a message naming the fault for each kind of bad input.
#include "listen_address.hpp"

#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>

using namespace shoal::view;

namespace {

/// The message ParseListen throws for `text` (fails when it throws nothing).
std::string ErrorOf(const std::string& text) {
  try {
    ParseListen(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  FAIL("ParseListen(\"" << text << "\") did not throw");
  return {};
}

}  // namespace

TEST_CASE("listen address: IPv4, bracketed IPv6 and localhost with a port", "[listen]") {
  const auto a = ParseListen("127.0.0.1:8765");
  CHECK(a.address == "127.0.0.1");
  CHECK(a.port == 8765);
  CHECK(ParseListen("0.0.0.0:0").port == 0);  // any free port
  CHECK(ParseListen("0.0.0.0:65535").port == 65535);
  const auto v6 = ParseListen("[::1]:80");
  CHECK(v6.address == "::1");
  CHECK(v6.port == 80);
  CHECK(ParseListen("localhost:9000").address == "127.0.0.1");
}

TEST_CASE("listen address: a missing port is named", "[listen]") {
  CHECK_THAT(ErrorOf("127.0.0.1"), Catch::Contains("\"127.0.0.1\": missing port"));
  CHECK_THAT(ErrorOf("127.0.0.1:"), Catch::Contains("missing port"));
  CHECK_THAT(ErrorOf(""), Catch::Contains("missing port"));
}

TEST_CASE("listen address: a port out of range or not a number is named", "[listen]") {
  CHECK_THAT(ErrorOf("127.0.0.1:65536"), Catch::Contains("port 65536 out of range (0-65535)"));
  CHECK_THAT(ErrorOf("127.0.0.1:99999999999999999999"), Catch::Contains("out of range"));
  CHECK_THAT(ErrorOf("127.0.0.1:http"), Catch::Contains("port \"http\" is not a number"));
  CHECK_THAT(ErrorOf("127.0.0.1:-1"), Catch::Contains("is not a number"));
  CHECK_THAT(ErrorOf("127.0.0.1:+80"), Catch::Contains("is not a number"));
  CHECK_THAT(ErrorOf("127.0.0.1:80 "), Catch::Contains("is not a number"));
}

TEST_CASE("listen address: a missing or bad address is named", "[listen]") {
  CHECK_THAT(ErrorOf(":8765"), Catch::Contains("missing address"));
  CHECK_THAT(ErrorOf("example.org:80"), Catch::Contains("bad address \"example.org\""));
  CHECK_THAT(ErrorOf("256.0.0.1:80"), Catch::Contains("bad address \"256.0.0.1\""));
  CHECK_THAT(ErrorOf("[127.0.0.1]:80"), Catch::Contains("bad address"));
  CHECK_THAT(ErrorOf("[]:80"), Catch::Contains("bad address"));
  CHECK_THAT(ErrorOf("::1:80"), Catch::Contains("needs brackets"));
}

TEST_CASE("listen address: formatted back with brackets for IPv6", "[listen]") {
  CHECK(FormatListen("127.0.0.1", 8765) == "127.0.0.1:8765");
  CHECK(FormatListen("::1", 0) == "[::1]:0");
}
