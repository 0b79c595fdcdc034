// SPDX-License-Identifier: Apache-2.0
#include "view_node.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "listen_address.hpp"
#include "page_files.hpp"
#include "replay.hpp"

namespace shoal::view {

namespace {

/// GET /api/clients: every connected client's queue, what it was sent and
/// what it lost to a full queue (a client that reads too slowly).
std::string ClientsJson(const std::vector<ClientStats>& clients) {
  nlohmann::json out = nlohmann::json::array();
  for (const ClientStats& c : clients) {
    out.push_back({{"id", c.id},
                   {"remote", c.remote},
                   {"subscriptions", c.subscriptions},
                   {"queued_frames", c.queued_frames},
                   {"queued_bytes", c.queued_bytes},
                   {"sent", c.sent},
                   {"dropped", c.dropped}});
  }
  return out.dump();
}

}  // namespace

ViewNode::ViewNode(const ViewOptions& o) : opt_(o) {
  if (!o.replay.empty()) replay_ = std::make_unique<Replay>(o.replay, o.speed);
  server_ = std::make_unique<FoxgloveServer>(o.address, o.port, "shoal-view", PageFiles());
  // Called on the server's I/O thread, where the client list is read directly.
  server_->SetApiHandler(
      [s = server_.get(), r = replay_.get()](std::string_view t) -> std::optional<std::string> {
        const std::string_view path = t.substr(0, t.find('?'));
        if (path == "/api/clients") return ClientsJson(s->clients());
        if (r) return r->Api(t);
        return std::nullopt;
      });
  if (replay_) {
    replay_->Start(*server_);
  } else {
    participant_ = std::make_unique<dds::Participant>(o.domain, nullptr, "shoal-view",
                                                      o.security ? &*o.security : nullptr);
    sink_ = std::make_unique<FoxgloveSink>(*server_);
    record::ObserverOptions oo;
    oo.delivery = dds::RawTap::Delivery::kBestEffort;  // a stuck viewer holds no writer up
    oo.every_steps = o.every_steps;
    observer_ = std::make_unique<record::RunObserver>(
        *participant_, dds::QosOptions{o.liveliness_lease, dds::kRecorderReaderDepth}, oo, *sink_);
    observer_->Start();
  }
  std::printf("shoal-view: http://%s/%s\n", FormatListen(o.address, server_->port()).c_str(),
              replay_ ? " (replay)" : "");
  std::fflush(stdout);
}

ViewNode::~ViewNode() {
  if (observer_) observer_->Stop();
  if (replay_) replay_->Stop();
}

int ViewNode::Run() {
  std::thread waiter;
  if (replay_ && opt_.exit_at_end) {
    waiter = std::thread([this] {
      replay_->WaitEnd();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ended_ = true;
      }
      wake_.notify_all();
    });
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [&] { return stop_ || ended_; });
  }
  if (replay_) replay_->Stop();  // WaitEnd returns too
  if (waiter.joinable()) waiter.join();
  if (replay_ && !replay_->error().empty()) return 1;
  return stop_ ? 130 : 0;
}

void ViewNode::Wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
}

}  // namespace shoal::view
