#include <vacgrasp/hmi/event_hub.hpp>

#include <algorithm>

namespace vacgrasp {
namespace hmi {

std::string sse_record(const std::string& event, const std::string& data) {
  // The data is one line of JSON (nlohmann's dump() escapes newlines).
  return "event: " + event + "\ndata: " + data + "\n\n";
}

EventHub::Subscription::~Subscription() {
  std::lock_guard<std::mutex> lock(hub_.mutex_);
  hub_.clients_.erase(std::remove(hub_.clients_.begin(), hub_.clients_.end(), this), hub_.clients_.end());
}

bool EventHub::Subscription::next(std::string& record, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(hub_.mutex_);
  hub_.changed_.wait_for(lock, timeout, [&] { return hub_.closed_ || !queue_.empty(); });
  if (hub_.closed_ || queue_.empty()) return false;
  record = std::move(queue_.front());
  queue_.pop_front();
  return true;
}

std::uint64_t EventHub::Subscription::dropped() const {
  std::lock_guard<std::mutex> lock(hub_.mutex_);
  return dropped_;
}

std::unique_ptr<EventHub::Subscription> EventHub::subscribe(std::size_t max_clients) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_ || clients_.size() >= max_clients) return nullptr;
  std::unique_ptr<Subscription> s(new Subscription(*this));
  for (const auto& [name, record] : retained_) s->queue_.push_back(record);
  clients_.push_back(s.get());
  return s;
}

void EventHub::publish(const std::string& event, const std::string& data, bool retain) {
  std::string record = sse_record(event, data);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Subscription* c : clients_) {
      c->queue_.push_back(record);
      while (c->queue_.size() > max_queued_) {
        c->queue_.pop_front();
        ++c->dropped_;
        ++dropped_;
      }
    }
    if (retain) retained_[event] = std::move(record);
  }
  changed_.notify_all();
}

void EventHub::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool EventHub::closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_;
}

std::size_t EventHub::clients() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clients_.size();
}

std::uint64_t EventHub::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

}  // namespace hmi
}  // namespace vacgrasp
