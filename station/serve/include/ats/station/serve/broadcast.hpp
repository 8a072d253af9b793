// broadcast.hpp — Server-Sent Events: one queue per watching browser, fed by the
// supervisor, drained by that browser's HTTP connection.
//
// Frame format (https://html.spec.whatwg.org/multipage/server-sent-events.html):
//     event: NAME\ndata: ONE-LINE-JSON\n\n
// A browser that reads too slowly (more than max_queued frames waiting) is
// disconnected rather than letting its queue grow; EventSource reconnects by itself
// and the first frame of every connection is a full snapshot, so nothing is lost on
// screen. Thread-safe.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station::serve {

/// "event: NAME\ndata: JSON\n\n" (the JSON is dumped on one line; NaN becomes null).
std::string sse_frame(std::string_view event, const nlohmann::json& data);

class Subscriber {
 public:
  explicit Subscriber(std::size_t max_queued) : max_queued_(max_queued) {}
  /// Frames queued so far, waiting up to `timeout` for the first one (empty on a
  /// timeout). nullopt once closed and drained: the connection should end.
  std::optional<std::vector<std::string>> wait(std::chrono::milliseconds timeout);
  /// Queue a frame; closes the subscriber instead when the queue is full.
  void push(std::string frame);
  void close();
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::string> queue_;
  std::size_t max_queued_;
  bool closed_ = false;
};

class Broadcast {
 public:
  explicit Broadcast(std::size_t max_queued = 4096) : max_queued_(max_queued) {}
  /// A new subscriber whose queue starts with `first_frame` (the snapshot). Call
  /// under the same lock that orders publish() calls, so no frame falls between.
  std::shared_ptr<Subscriber> subscribe(std::string first_frame);
  /// Queue `frame` for every open subscriber; forget the closed ones.
  void publish(const std::string& frame);
  /// Close every subscriber (their connections end after what is queued).
  void close_all();
  std::size_t subscribers() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<Subscriber>> subs_;
  std::size_t max_queued_;
};

}  // namespace ats::station::serve
