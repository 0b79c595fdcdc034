// SPDX-License-Identifier: Apache-2.0
// A FoxgloveServer for the node tests of the server (tests/node/ws_*.mjs).
//
// Serves three channels: /probe/json (json), /probe/cdr (cdr: the CDR of
// probe::Blob {uint32 seq; sequence<uint8> data}, data[k] = (seq + k) mod
// 256, --size bytes in all) and /probe/latched (json, latched, published
// once at start), and a small page over HTTP ("/", "/probe.css", and
// /api/echo answering {"target": "<the request target>"}).
//
// Prints "listening PORT" once bound, then takes commands on stdin, one a
// line, answering each with one JSON line on stdout:
//   publish      publishes --count messages on each of json and cdr at --rate,
//                message i at log time 1 s + i / rate, on the probe's own
//                schedule; answers with how many it published, how long the
//                loop took against its nominal schedule and the longest
//                Publish call, from its own clock;
//   stats        the server's dropped() and clients();
//   unadvertise  removes /probe/cdr.
// It ends (exit 0, after a last {"event": "stopped"} line) when stdin closes
// or after --time-limit seconds. A port that cannot be bound: the server's
// message on stderr, exit 1.
#include <fmt/format.h>
#include <poll.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/command_line.hpp"
#include "foxglove_server.hpp"
#include "listen_address.hpp"

namespace {

using shoal::view::ChannelSpec;
using shoal::view::FoxgloveServer;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr std::uint64_t kFirstLogTimeNs = 1'000'000'000;
constexpr const char* kPageBody = "<!doctype html><title>foxglove probe</title><p>probe page</p>\n";

struct Options {
  std::string listen = "127.0.0.1:0";
  int port = -1;
  int count = 200;
  double rate = 100.0;
  std::size_t size = 1024;
  std::size_t queue_bytes = std::size_t{4} << 20;
  double time_limit = 120.0;
};

struct Channels {
  std::uint32_t json = 0, cdr = 0, latched = 0;
};

void Say(const json& j) { std::cout << j.dump() << std::endl; }

std::span<const std::byte> Bytes(const std::string& s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

/// The CDR (little-endian, with its encapsulation header) of probe::Blob.
std::string Blob(std::uint32_t seq, std::size_t size) {
  const std::size_t n = std::max<std::size_t>(size, 12) - 12;
  std::string out = {0x00, 0x01, 0x00, 0x00};
  for (const std::uint32_t v : {seq, static_cast<std::uint32_t>(n)}) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffU));
  }
  for (std::size_t k = 0; k < n; ++k) out.push_back(static_cast<char>((seq + k) & 0xffU));
  return out;
}

Channels AdvertiseAll(FoxgloveServer& server) {
  Channels c;
  c.json = server.Advertise({"/probe/json", "json", "probe.Counter",
                             R"({"type":"object","properties":{"seq":{"type":"integer"}}})",
                             "jsonschema"});
  c.cdr = server.Advertise({"/probe/cdr", "cdr", "probe::Blob",
                            "module probe { struct Blob { uint32 seq; sequence<uint8> data; }; };",
                            "omgidl"});
  ChannelSpec latched{
      "/probe/latched", "json",
      "probe.Scene",    R"({"type":"object","properties":{"scene":{"type":"string"}}})",
      "jsonschema",     true};
  c.latched = server.Advertise(latched);
  server.Publish(c.latched, kFirstLogTimeNs, Bytes(R"({"scene":"probe"})"));
  return c;
}

void PublishLoop(FoxgloveServer& server, const Channels& c, const Options& o) {
  const auto period = std::chrono::duration<double>(1.0 / o.rate);
  const auto period_ns = static_cast<std::uint64_t>(1e9 / o.rate);
  const auto t0 = Clock::now();
  std::vector<double> calls_us;  // each message's two Publish calls
  calls_us.reserve(static_cast<std::size_t>(o.count));
  int published = 0;
  for (int i = 0; i < o.count; ++i) {
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(period * i));
    const std::uint64_t t = kFirstLogTimeNs + static_cast<std::uint64_t>(i) * period_ns;
    const std::string text = json{{"seq", i}}.dump();
    const std::string blob = Blob(static_cast<std::uint32_t>(i), o.size);
    const auto a = Clock::now();
    server.Publish(c.json, t, Bytes(text));
    server.Publish(c.cdr, t, Bytes(blob));
    calls_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
    ++published;
  }
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  const double elapsed_ms = ms(Clock::now() - t0);
  std::sort(calls_us.begin(), calls_us.end());
  const auto quantile = [&](double q) {
    const auto last = static_cast<double>(calls_us.size() - 1);
    return calls_us.empty() ? 0.0 : calls_us[static_cast<std::size_t>(q * last)];
  };
  Say({{"event", "published"},
       {"count", published},
       {"elapsed_ms", elapsed_ms},
       {"nominal_ms", ms(period * std::max(0, o.count - 1))},
       {"publish_p50_us", quantile(0.5)},
       {"publish_p99_us", quantile(0.99)},
       {"publish_max_us", quantile(1.0)},
       {"dropped", server.dropped()}});
}

void Stats(const FoxgloveServer& server) {
  json clients = json::array();
  for (const auto& s : server.clients()) {
    clients.push_back({{"id", s.id},
                       {"remote", s.remote},
                       {"subscriptions", s.subscriptions},
                       {"queued_frames", s.queued_frames},
                       {"queued_bytes", s.queued_bytes},
                       {"sent", s.sent},
                       {"dropped", s.dropped}});
  }
  Say({{"event", "stats"}, {"dropped", server.dropped()}, {"clients", clients}});
}

/// Reads stdin's lines until it closes or `deadline`; false at the deadline.
template <class Handle>
bool Commands(Clock::time_point deadline, Handle handle) {
  std::string pending;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd fd{STDIN_FILENO, POLLIN, 0};
    if (poll(&fd, 1, static_cast<int>(std::min<long>(left.count(), 1000))) <= 0) continue;
    char buffer[4096];
    const ssize_t n = read(STDIN_FILENO, buffer, sizeof buffer);
    if (n <= 0) return true;
    pending.append(buffer, static_cast<std::size_t>(n));
    for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
      handle(pending.substr(0, nl));
      pending.erase(0, nl + 1);
    }
  }
}

int Serve(const Options& o, const shoal::view::ListenAddress& at) {
  const shoal::view::Page page = {{"/", {"text/html; charset=utf-8", kPageBody}},
                                  {"/probe.css", {"text/css", "p { color: teal; }\n"}}};
  std::optional<FoxgloveServer> server;
  try {
    server.emplace(at.address, at.port, "foxglove_probe", page,
                   shoal::view::ServerOptions{{o.queue_bytes, 4096}});
  } catch (const std::runtime_error& e) {
    std::cerr << "foxglove_probe: " << e.what() << "\n";
    return 1;
  }
  server->SetApiHandler([](std::string_view target) -> std::optional<std::string> {
    if (target.rfind("/api/echo", 0) != 0) return std::nullopt;
    return json{{"target", target}}.dump();
  });
  const Channels c = AdvertiseAll(*server);
  std::cout << "listening " << server->port() << std::endl;

  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(o.time_limit));
  const bool closed = Commands(deadline, [&](const std::string& line) {
    if (line == "publish") {
      PublishLoop(*server, c, o);
    } else if (line == "stats") {
      Stats(*server);
    } else if (line == "unadvertise") {
      server->Unadvertise(c.cdr);
      Say({{"event", "unadvertised"}, {"channel", c.cdr}});
    } else {
      Say({{"event", "error"}, {"message", "unknown command: " + line}});
    }
  });
  const auto t = Clock::now();
  server.reset();
  Say({{"event", "stopped"},
       {"reason", closed ? "stdin closed" : "time limit"},
       {"stop_ms", std::chrono::duration<double, std::milli>(Clock::now() - t).count()}});
  return 0;
}

int Main(int argc, char** argv) {
  // The log goes to stderr: stdout is the test's.
  spdlog::set_default_logger(spdlog::stderr_color_mt("probe"));
  CLI::App app{"A Foxglove WebSocket server with test channels (tests/node/ws_*.mjs)"};
  Options o;
  app.add_option("--listen", o.listen, "ADDR:PORT to listen on")->capture_default_str();
  app.add_option("--port", o.port, "listen on 127.0.0.1:PORT (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->excludes("--listen");
  app.add_option("--count", o.count, "messages per channel for 'publish'")
      ->check(CLI::Range(0, 10'000'000))
      ->capture_default_str();
  app.add_option("--rate", o.rate, "messages per second and channel")
      ->check(CLI::Range(0.1, 1e6))
      ->capture_default_str();
  app.add_option("--size", o.size, "bytes of each /probe/cdr message (at least 12)")
      ->check(CLI::Range(std::size_t{12}, std::size_t{64} << 20))
      ->capture_default_str();
  app.add_option("--queue-bytes", o.queue_bytes, "each client's queue budget (bytes)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--time-limit", o.time_limit, "seconds before it ends by itself")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  if (const auto code = shoal::cli::Parse(app, "foxglove_probe", argc, argv)) return *code;
  shoal::view::ListenAddress at;
  try {
    at = o.port >= 0 ? shoal::view::ListenAddress{"127.0.0.1", static_cast<std::uint16_t>(o.port)}
                     : shoal::view::ParseListen(o.listen);
  } catch (const std::invalid_argument& e) {
    std::cerr << "foxglove_probe: --listen: " << e.what() << "\n";
    return 2;
  }
  return Serve(o, at);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "foxglove_probe: " << e.what() << "\n";
    return 1;
  }
}
