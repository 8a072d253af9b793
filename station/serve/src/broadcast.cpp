#include "ats/station/serve/broadcast.hpp"

#include <algorithm>

namespace ats::station::serve {

std::string sse_frame(std::string_view event, const nlohmann::json& data) {
  std::string out = "event: ";
  out.append(event);
  out += "\ndata: ";
  // Invalid UTF-8 from a device name must not throw: replace it.
  out += data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out += "\n\n";
  return out;
}

std::optional<std::vector<std::string>> Subscriber::wait(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return closed_ || !queue_.empty(); });
  if (queue_.empty() && closed_) return std::nullopt;
  std::vector<std::string> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
  queue_.clear();
  return out;
}

void Subscriber::push(std::string frame) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    if (queue_.size() >= max_queued_) {
      queue_.clear();
      closed_ = true;
    } else {
      queue_.push_back(std::move(frame));
    }
  }
  cv_.notify_all();
}

void Subscriber::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool Subscriber::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

std::shared_ptr<Subscriber> Broadcast::subscribe(std::string first_frame) {
  auto s = std::make_shared<Subscriber>(max_queued_);
  s->push(std::move(first_frame));
  std::lock_guard lock(mutex_);
  subs_.push_back(s);
  return s;
}

void Broadcast::publish(const std::string& frame) {
  std::lock_guard lock(mutex_);
  std::erase_if(subs_, [](const auto& s) { return s->closed(); });
  for (auto& s : subs_) s->push(frame);
}

void Broadcast::close_all() {
  std::lock_guard lock(mutex_);
  for (auto& s : subs_) s->close();
  subs_.clear();
}

std::size_t Broadcast::subscribers() const {
  std::lock_guard lock(mutex_);
  return subs_.size();
}

}  // namespace ats::station::serve
