// SPDX-License-Identifier: Apache-2.0
#include "http_route.hpp"

#include <exception>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace shoal::view {
namespace {

HttpReply Text(unsigned status, std::string body) {
  return {status, "text/plain; charset=utf-8", std::move(body)};
}

HttpReply JsonError(unsigned status, std::string_view what) {
  const nlohmann::json j = {{"error", what}};
  return {status, "application/json",
          j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
}

HttpReply CallApi(std::string_view target, const ApiHandler& api) {
  if (!api) return Text(404, "no API on this server\n");
  try {
    auto body = api(target);
    if (!body) return Text(404, "not found: " + std::string(target) + "\n");
    return {200, "application/json", std::move(*body)};
  } catch (const std::invalid_argument& e) {
    return JsonError(400, e.what());
  } catch (const std::exception& e) {
    return JsonError(500, e.what());
  }
}

}  // namespace

HttpReply RouteHttp(std::string_view method, std::string_view target, const Page& page,
                    const ApiHandler& api) {
  if (method != "GET" && method != "HEAD") {
    return Text(405, "method " + std::string(method) + " not allowed (GET, HEAD)\n");
  }
  const std::string path(target.substr(0, target.find_first_of("?#")));
  if (path.rfind("/api/", 0) == 0) return CallApi(target, api);
  auto it = page.find(path);
  if (it == page.end() && path == "/") it = page.find("/index.html");
  if (it == page.end()) return Text(404, "not found: " + path + "\n");
  return {200, it->second.first, it->second.second};
}

}  // namespace shoal::view
