#include "inproc_transport.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace vacgrasp {
namespace {

// keep_all history is bounded as in the vendor transports (docs/graph.md).
constexpr std::size_t kKeepAllLimit = 5000;

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// DDS's requested-vs-offered compatibility: the writer offers at least what
// the reader asks for.
bool compatible(const QosSpec& writer, const QosSpec& reader) {
  if (reader.reliable && !writer.reliable) return false;
  if (reader.transient_local && !writer.transient_local) return false;
  return true;
}

struct StoredSample {
  std::vector<std::uint8_t> cdr;
  std::int64_t source_time_ns = 0;
};

struct WriterState {
  std::string type_name;
  QosSpec qos;
  std::deque<StoredSample> history;  // transient_local only: what late readers get
};

// Shared between the registry and the writes delivering to it at the moment,
// so a reader can leave while another thread is about to call it.
struct ReaderState {
  std::string type_name;
  QosSpec qos;
  SampleHandler handler;
  // Held while the handler runs: serializes calls (one at a time per reader,
  // as a DDS listener) and lets the destructor wait for a running call.
  // Recursive so a handler that writes to its own topic, or destroys its own
  // reader, does not deadlock on itself.
  std::recursive_mutex call_mutex;
  bool alive = true;  // guarded by call_mutex
};

struct TopicEntry {
  std::string name;
  std::vector<WriterState*> writers;                   // owned by the InprocWriter objects
  std::vector<std::shared_ptr<ReaderState>> readers;
};

// Everything the endpoints of one transport share; `mutex` guards `topics`
// and every WriterState. No thread waits for a reader's call_mutex while it
// holds `mutex`, so handlers may write, and create or destroy endpoints.
struct Bus {
  mutable std::mutex mutex;
  std::map<std::string, TopicEntry> topics;

  // The type of a topic's existing endpoints, empty when it has none.
  static const std::string* topic_type(const TopicEntry& t) {
    if (!t.writers.empty()) return &t.writers.front()->type_name;
    if (!t.readers.empty()) return &t.readers.front()->type_name;
    return nullptr;
  }

  void check_type(const TopicEntry& t, const std::string& type_name, const char* endpoint) const {
    const std::string* existing = topic_type(t);
    if (existing != nullptr && *existing != type_name) {
      throw std::runtime_error("middleware inproc: cannot create a " + std::string(endpoint) + " of " + type_name +
                               " on topic '" + t.name + "': the topic's " +
                               (t.writers.empty() ? "readers carry " : "writers carry ") + *existing +
                               " (one topic, one type)");
    }
  }

  void erase_if_unused(const std::string& topic) {
    auto it = topics.find(topic);
    if (it != topics.end() && it->second.writers.empty() && it->second.readers.empty()) topics.erase(it);
  }
};

void deliver(ReaderState& reader, RawSample&& sample) {
  std::lock_guard<std::recursive_mutex> call(reader.call_mutex);
  if (reader.alive) reader.handler(std::move(sample));
}

class InprocWriter : public TransportWriter {
 public:
  InprocWriter(Bus& bus, std::string topic, std::string type_name, const QosSpec& qos)
      : bus_(bus), topic_(std::move(topic)) {
    state_.type_name = std::move(type_name);
    state_.qos = qos;
    std::lock_guard<std::mutex> lock(bus_.mutex);
    TopicEntry& t = bus_.topics[topic_];
    t.name = topic_;
    bus_.check_type(t, state_.type_name, "writer");
    t.writers.push_back(&state_);
  }

  ~InprocWriter() override {
    std::lock_guard<std::mutex> lock(bus_.mutex);
    auto& writers = bus_.topics[topic_].writers;
    writers.erase(std::remove(writers.begin(), writers.end(), &state_), writers.end());
    bus_.erase_if_unused(topic_);
  }

  void write(const std::vector<std::uint8_t>& cdr) override { write_at(cdr, system_now_ns()); }

  // The sample keeps the given source time (the replay clock's, under `clock: replay`).
  void write_at(const std::vector<std::uint8_t>& cdr, std::int64_t source_time_ns) override {
    std::vector<std::shared_ptr<ReaderState>> targets;
    {
      // History and the reader snapshot change together, so a reader created
      // meanwhile gets this sample either from the history or live, never twice.
      std::lock_guard<std::mutex> lock(bus_.mutex);
      if (state_.qos.transient_local) {
        state_.history.push_back(StoredSample{cdr, source_time_ns});
        const std::size_t keep =
            state_.qos.keep_all ? kKeepAllLimit : static_cast<std::size_t>(std::max(1, state_.qos.depth));
        while (state_.history.size() > keep) state_.history.pop_front();
      }
      for (const auto& r : bus_.topics[topic_].readers) {
        if (compatible(state_.qos, r->qos)) targets.push_back(r);
      }
    }
    for (const auto& r : targets) deliver(*r, sample(cdr, source_time_ns));
  }

  const std::string& topic() const override { return topic_; }
  const std::string& type_name() const override { return state_.type_name; }
  int matched_readers() const override {
    std::lock_guard<std::mutex> lock(bus_.mutex);
    const auto it = bus_.topics.find(topic_);
    if (it == bus_.topics.end()) return 0;
    return static_cast<int>(std::count_if(it->second.readers.begin(), it->second.readers.end(),
                                          [&](const auto& r) { return compatible(state_.qos, r->qos); }));
  }

 private:
  RawSample sample(const std::vector<std::uint8_t>& cdr, std::int64_t source_time_ns) const {
    RawSample s;
    s.topic = topic_;
    s.type_name = state_.type_name;
    s.cdr = cdr;
    s.source_time_ns = source_time_ns;
    s.receive_time_ns = system_now_ns();
    return s;
  }

  Bus& bus_;
  std::string topic_;
  WriterState state_;
};

class InprocReader : public TransportReader {
 public:
  InprocReader(Bus& bus, std::string topic, std::string type_name, const QosSpec& qos, SampleHandler handler)
      : bus_(bus), topic_(std::move(topic)), state_(std::make_shared<ReaderState>()) {
    state_->type_name = std::move(type_name);
    state_->qos = qos;
    state_->handler = std::move(handler);
    // The call lock is taken before the reader becomes visible, so live
    // samples written meanwhile wait until the history has been handed over.
    std::unique_lock<std::recursive_mutex> call(state_->call_mutex);
    std::vector<StoredSample> history;
    {
      std::lock_guard<std::mutex> lock(bus_.mutex);
      TopicEntry& t = bus_.topics[topic_];
      t.name = topic_;
      bus_.check_type(t, state_->type_name, "reader");
      t.readers.push_back(state_);
      if (qos.transient_local) {
        for (const WriterState* w : t.writers) {
          if (!compatible(w->qos, qos)) continue;
          // The reader's own history bounds what it can receive.
          const std::size_t keep = qos.keep_all ? w->history.size()
                                                : std::min(w->history.size(), static_cast<std::size_t>(std::max(1, qos.depth)));
          history.insert(history.end(), w->history.end() - static_cast<std::ptrdiff_t>(keep), w->history.end());
        }
      }
    }
    // Several writers' histories: oldest first, as they were written.
    std::stable_sort(history.begin(), history.end(),
                     [](const StoredSample& a, const StoredSample& b) { return a.source_time_ns < b.source_time_ns; });
    for (auto& h : history) {
      RawSample s;
      s.topic = topic_;
      s.type_name = state_->type_name;
      s.cdr = std::move(h.cdr);
      s.source_time_ns = h.source_time_ns;
      s.receive_time_ns = system_now_ns();
      state_->handler(std::move(s));
    }
  }

  ~InprocReader() override {
    {
      std::lock_guard<std::mutex> lock(bus_.mutex);
      auto& readers = bus_.topics[topic_].readers;
      readers.erase(std::remove(readers.begin(), readers.end(), state_), readers.end());
      bus_.erase_if_unused(topic_);
    }
    // Waits for a call running on another thread; writes that took a
    // snapshot before the erase see `alive == false` and skip the handler.
    std::lock_guard<std::recursive_mutex> call(state_->call_mutex);
    state_->alive = false;
  }

  int matched_writers() const override {
    std::lock_guard<std::mutex> lock(bus_.mutex);
    const auto it = bus_.topics.find(topic_);
    if (it == bus_.topics.end()) return 0;
    return static_cast<int>(std::count_if(it->second.writers.begin(), it->second.writers.end(),
                                          [&](const WriterState* w) { return compatible(w->qos, state_->qos); }));
  }

 private:
  Bus& bus_;
  std::string topic_;
  std::shared_ptr<ReaderState> state_;
};

class InprocTransport : public Transport {
 public:
  std::unique_ptr<TransportWriter> create_writer(const std::string& topic, const std::string& type_name,
                                                 const QosSpec& qos) override {
    return std::make_unique<InprocWriter>(bus_, topic, type_name, qos);
  }
  std::unique_ptr<TransportReader> create_reader(const std::string& topic, const std::string& type_name,
                                                 const QosSpec& qos, SampleHandler on_sample) override {
    return std::make_unique<InprocReader>(bus_, topic, type_name, qos, std::move(on_sample));
  }
  std::vector<DiscoveredTopic> discovered_topics() const override {
    std::lock_guard<std::mutex> lock(bus_.mutex);
    std::vector<DiscoveredTopic> out;
    for (const auto& [name, t] : bus_.topics) {  // std::map: sorted by name, like the vendor transports
      const std::string* type = Bus::topic_type(t);
      if (type == nullptr) continue;
      out.push_back(DiscoveredTopic{name, *type, static_cast<int>(t.writers.size()), static_cast<int>(t.readers.size())});
    }
    return out;
  }

 private:
  Bus bus_;
};

}  // namespace

std::unique_ptr<Transport> make_inproc_transport(const TransportConfig& config) {
  if (config.security) {
    throw std::runtime_error("dds.security is implemented for middleware fastdds only (middleware: inproc)");
  }
  return std::make_unique<InprocTransport>();
}

}  // namespace vacgrasp
