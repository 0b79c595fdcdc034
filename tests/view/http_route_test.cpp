// SPDX-License-Identifier: Apache-2.0
// The HTTP side of shoal-view's port (agents/view/http_route.hpp): the
// page's files, /api/ to the handler, 404 and 405.
#include "http_route.hpp"

#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>

using namespace shoal::view;

namespace {

const Page kPage = {{"/", {"text/html; charset=utf-8", "<html>view</html>"}},
                    {"/view.js", {"text/javascript", "draw();"}}};

}  // namespace

TEST_CASE("http route: the page's files by path, the query left out", "[http_route]") {
  const auto root = RouteHttp("GET", "/", kPage, nullptr);
  CHECK(root.status == 200);
  CHECK(root.content_type == "text/html; charset=utf-8");
  CHECK(root.body == "<html>view</html>");
  const auto js = RouteHttp("HEAD", "/view.js?v=3", kPage, nullptr);
  CHECK(js.status == 200);
  CHECK(js.body == "draw();");  // the server leaves HEAD's body out
  // "/" falls back to /index.html.
  const Page index = {{"/index.html", {"text/html", "index"}}};
  CHECK(RouteHttp("GET", "/", index, nullptr).body == "index");
}

TEST_CASE("http route: an unknown path is 404, a method other than GET or HEAD 405",
          "[http_route]") {
  const auto nope = RouteHttp("GET", "/nope?x=1", kPage, nullptr);
  CHECK(nope.status == 404);
  CHECK(nope.content_type.rfind("text/plain", 0) == 0);
  CHECK(nope.body == "not found: /nope\n");
  CHECK(RouteHttp("GET", "/view.js/", kPage, nullptr).status == 404);
  const auto post = RouteHttp("POST", "/", kPage, nullptr);
  CHECK(post.status == 405);
  CHECK(post.body == "method POST not allowed (GET, HEAD)\n");
}

TEST_CASE("http route: /api/ goes to the handler with the whole target", "[http_route]") {
  std::string seen;
  const ApiHandler api = [&](std::string_view target) -> std::optional<std::string> {
    seen = target;
    if (target.rfind("/api/replay", 0) == 0) return R"({"playing": true})";
    if (target.rfind("/api/bad", 0) == 0) throw std::invalid_argument("speed must be > 0");
    if (target.rfind("/api/broken", 0) == 0) throw std::runtime_error("no file");
    return std::nullopt;
  };
  const auto ok = RouteHttp("GET", "/api/replay?play=1&speed=2", kPage, api);
  CHECK(seen == "/api/replay?play=1&speed=2");
  CHECK(ok.status == 200);
  CHECK(ok.content_type == "application/json");
  CHECK(ok.body == R"({"playing": true})");
  CHECK(RouteHttp("GET", "/api/other", kPage, api).status == 404);
  const auto bad = RouteHttp("GET", "/api/bad?speed=0", kPage, api);
  CHECK(bad.status == 400);
  CHECK(bad.body == R"({"error":"speed must be > 0"})");
  const auto broken = RouteHttp("GET", "/api/broken", kPage, api);
  CHECK(broken.status == 500);
  CHECK(broken.body == R"({"error":"no file"})");
  // Without a handler every /api/ path is 404.
  CHECK(RouteHttp("GET", "/api/replay", kPage, nullptr).status == 404);
}
