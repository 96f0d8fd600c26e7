#include <vacgrasp/runtime/transport.hpp>

#include <stdexcept>

namespace vacgrasp {

std::unique_ptr<Transport> make_fastdds_transport(const TransportConfig& config);
std::unique_ptr<Transport> make_cyclonedds_transport(const TransportConfig& config);

std::unique_ptr<Transport> make_transport(const TransportConfig& config) {
  if (config.middleware == "fastdds") return make_fastdds_transport(config);
  if (config.middleware == "cyclonedds") return make_cyclonedds_transport(config);
  throw std::runtime_error("middleware '" + config.middleware +
                           "' is not available in this build (available: fastdds, cyclonedds)");
}

}  // namespace vacgrasp
