// Server-sent events fan-out: every client gets its own bounded queue, so a
// slow page never slows the publisher; when a queue is full its oldest event
// is dropped and counted. The latest event of each name is kept and handed to
// a client that connects, so a new page shows the whole state at once.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vacgrasp {
namespace hmi {

// One SSE record: "event: NAME\ndata: JSON\n\n".
std::string sse_record(const std::string& event, const std::string& data);

class EventHub {
 public:
  explicit EventHub(std::size_t max_queued_per_client) : max_queued_(max_queued_per_client) {}
  EventHub(const EventHub&) = delete;
  EventHub& operator=(const EventHub&) = delete;

  class Subscription {
   public:
    ~Subscription();
    Subscription(const Subscription&) = delete;
    Subscription& operator=(const Subscription&) = delete;
    // The next record, waiting up to `timeout`; false on timeout or when the hub closed.
    bool next(std::string& record, std::chrono::milliseconds timeout);
    std::uint64_t dropped() const;

   private:
    friend class EventHub;
    explicit Subscription(EventHub& hub) : hub_(hub) {}
    EventHub& hub_;
    std::deque<std::string> queue_;  // guarded by hub_.mutex_
    std::uint64_t dropped_ = 0;
  };

  // Null when `max_clients` are connected already.
  std::unique_ptr<Subscription> subscribe(std::size_t max_clients);
  // Queues the record for every client; `retain` keeps it as the latest of its name.
  void publish(const std::string& event, const std::string& data, bool retain = true);
  void close();  // wakes every waiting client; next() returns false from now on
  bool closed() const;
  std::size_t clients() const;
  std::uint64_t dropped() const;  // over all clients, since start

 private:
  const std::size_t max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Subscription*> clients_;
  std::map<std::string, std::string> retained_;  // event name -> its latest record
  std::uint64_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace hmi
}  // namespace vacgrasp
