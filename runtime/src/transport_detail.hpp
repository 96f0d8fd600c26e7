// What the vendor transports (runtime/transport/fastdds/, runtime/transport/cyclonedds/) share
// behind the seam. Not installed: components never see it.
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/runtime/transport.hpp>

namespace vacgrasp {

// One writer or reader seen in discovery.
struct DiscoveredEndpoint {
  std::string topic;
  std::string type_name;
  bool is_writer = false;
};

// Endpoints counted per topic, sorted by topic name.
std::vector<DiscoveredTopic> count_by_topic(const std::vector<DiscoveredEndpoint>& endpoints);

}  // namespace vacgrasp
