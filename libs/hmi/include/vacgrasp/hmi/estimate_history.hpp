// Pairs a GraspCommand with the ObjectEstimate of its own frame. The solver
// works on frame N while perception already publishes frame N+1, so "the
// latest estimate" is often not the one a command's cups belong to; both
// carry the cloud's stamp as header.source_stamp.
#pragma once

#include <cstddef>
#include <deque>

#include <vacgrasp/messages.hpp>

namespace vacgrasp {
namespace hmi {

inline bool same_stamp(const vg::Time& a, const vg::Time& b) { return a.sec() == b.sec() && a.nanosec() == b.nanosec(); }

class EstimateHistory {
 public:
  explicit EstimateHistory(std::size_t keep = 16) : keep_(keep) {}
  void add(const vg::ObjectEstimate& e) {
    recent_.push_back(e);
    while (recent_.size() > keep_) recent_.pop_front();
  }
  // The estimate of the frame stamped `source_stamp`, or null.
  const vg::ObjectEstimate* find(const vg::Time& source_stamp) const {
    for (auto it = recent_.rbegin(); it != recent_.rend(); ++it)
      if (same_stamp(it->header().source_stamp(), source_stamp)) return &*it;
    return nullptr;
  }
  const vg::ObjectEstimate* latest() const { return recent_.empty() ? nullptr : &recent_.back(); }

 private:
  std::size_t keep_;
  std::deque<vg::ObjectEstimate> recent_;
};

}  // namespace hmi
}  // namespace vacgrasp
