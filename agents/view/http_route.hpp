// SPDX-License-Identifier: Apache-2.0
#pragma once
// What shoal-view answers to a plain HTTP request on its WebSocket port: the
// page's files, the extra endpoints under /api/ (replay control), 404
// otherwise. Pure: the server writes the reply.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace shoal::view {

/// The files served: path ("/", "/view.js") -> {content type, body}.
using Page = std::map<std::string, std::pair<std::string, std::string>>;

/// The endpoints under /api/: the request target (path and query, e.g.
/// "/api/replay?play=1") -> a JSON body, or nothing for 404. It may throw
/// std::invalid_argument for a bad request (400, the message in the body).
/// Called on the server's I/O thread: it must be quick and thread-safe.
using ApiHandler = std::function<std::optional<std::string>(std::string_view target)>;

struct HttpReply {
  unsigned status = 200;
  std::string content_type;
  std::string body;
};

/// The reply to `method` `target`. GET and HEAD only (405 otherwise; the
/// server leaves HEAD's body out); the path is the target without its query;
/// "/" falls back to "/index.html" when the page has no "/". An /api/ path
/// goes to `api` (404 without one); its std::invalid_argument is 400, any
/// other exception 500, both with {"error": "..."}.
HttpReply RouteHttp(std::string_view method, std::string_view target, const Page& page,
                    const ApiHandler& api);

}  // namespace shoal::view
