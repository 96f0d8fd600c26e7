#include <vacgrasp/runtime/transport.hpp>

#include <deque>
#include <map>
#include <mutex>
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

namespace {

// The default pull reader: create_reader()'s handler copies each sample (on
// the middleware thread) into a queue that take_next() empties.
class QueuedPullReader : public TransportReader {
 public:
  explicit QueuedPullReader(SampleNotice on_notice) : on_notice_(std::move(on_notice)) {}
  void attach(std::unique_ptr<TransportReader> inner) { inner_ = std::move(inner); }
  void push(RawSample&& sample) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      waiting_.push_back(std::move(sample));
    }
    if (on_notice_(*this)) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!waiting_.empty()) waiting_.pop_front();
    }
  }
  std::optional<RawSample> take_next() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (waiting_.empty()) return std::nullopt;
    RawSample s = std::move(waiting_.front());
    waiting_.pop_front();
    return s;
  }
  int matched_writers() const override { return inner_ ? inner_->matched_writers() : 0; }
  ~QueuedPullReader() override { inner_.reset(); }  // no handler runs into a dying queue

 private:
  SampleNotice on_notice_;
  std::mutex mutex_;
  std::deque<RawSample> waiting_;
  std::unique_ptr<TransportReader> inner_;
};

}  // namespace

std::unique_ptr<TransportReader> Transport::create_pull_reader(const std::string& topic, const std::string& type_name,
                                                               const QosSpec& qos, std::size_t queue_capacity,
                                                               SampleNotice on_notice) {
  (void)queue_capacity;  // the consumer's queue drops; this one follows its notices
  auto reader = std::make_unique<QueuedPullReader>(std::move(on_notice));
  QueuedPullReader* r = reader.get();
  reader->attach(create_reader(topic, type_name, qos, [r](RawSample&& s) { r->push(std::move(s)); }));
  return reader;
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
