#include <vacgrasp/runtime/transport.hpp>

#include <map>
#include <stdexcept>

#include "transport_detail.hpp"

namespace vacgrasp {

std::unique_ptr<Transport> make_fastdds_transport(const TransportConfig& config);
std::unique_ptr<Transport> make_cyclonedds_transport(const TransportConfig& config);
std::unique_ptr<Transport> make_inproc_transport(const TransportConfig& config);

std::vector<DiscoveredTopic> count_by_topic(const std::vector<DiscoveredEndpoint>& endpoints) {
  std::map<std::string, DiscoveredTopic> by_name;
  for (const auto& e : endpoints) {
    auto& t = by_name[e.topic];
    t.name = e.topic;
    t.type_name = e.type_name;
    (e.is_writer ? t.writers : t.readers)++;
  }
  std::vector<DiscoveredTopic> out;
  for (auto& [name, t] : by_name) out.push_back(t);
  return out;
}

std::unique_ptr<Transport> make_transport(const TransportConfig& config) {
  if (config.middleware == "fastdds") return make_fastdds_transport(config);
  if (config.middleware == "cyclonedds") {
    // Checked here too because `--middleware cyclonedds` overrides the graph's
    // choice after it was loaded. Secure Fast DDS <-> Cyclone handshakes fail
    // depending on the GUIDs (../shared/DDS-NOTES.md), Cyclone-to-Cyclone is future work.
    if (config.security) {
      throw std::runtime_error("dds.security is implemented for middleware fastdds only (middleware: cyclonedds)");
    }
    return make_cyclonedds_transport(config);
  }
  if (config.middleware == "inproc") return make_inproc_transport(config);
  throw std::runtime_error("middleware '" + config.middleware +
                           "' is not available in this build (available: fastdds, cyclonedds, inproc)");
}

}  // namespace vacgrasp
