// Collects what a transport reader receives, for the transport tests: they
// wait on a condition (n samples arrived), not on a clock.
#pragma once

#include <vacgrasp/runtime/transport.hpp>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <utility>
#include <vector>

namespace vacgrasp {
namespace testing {

class Inbox {
 public:
  // The reader's handler; the Inbox must outlive the reader.
  SampleHandler handler() {
    return [this](RawSample&& s) {
      std::lock_guard<std::mutex> lock(mutex_);
      samples_.push_back(std::move(s));
      cv_.notify_all();
    };
  }
  // True when at least n samples arrived within timeout_s.
  bool wait_for(std::size_t n, double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return samples_.size() >= n; });
  }
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.size();
  }
  std::vector<RawSample> samples() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<RawSample> samples_;
};

}  // namespace testing
}  // namespace vacgrasp
