#include "view_node.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

#include "listen_address.hpp"
#include "page_files.hpp"
#include "replay.hpp"

namespace shoal::view {

ViewNode::ViewNode(const ViewOptions& o) : opt_(o) {
  if (!o.replay.empty()) replay_ = std::make_unique<Replay>(o.replay, o.speed);
  server_ = std::make_unique<FoxgloveServer>(o.address, o.port, "shoal-view", PageFiles());
  if (replay_) {
    server_->SetApiHandler([r = replay_.get()](std::string_view t) { return r->Api(t); });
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
