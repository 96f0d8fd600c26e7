// The middleware seam. The runtime and the tools talk to DDS only through
// these classes; each vendor implements them in one folder (runtime/transport/<vendor>/).
// Samples cross this seam as serialized CDR bytes, so one implementation serves
// every topic type, and recorders see exactly the bytes that were on the wire.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vacgrasp/component.hpp>

namespace vacgrasp {

// The shared memory one data-sharing writer may preallocate (its pool of
// 2 x depth + 1 payloads of QosSpec::max_sample_bytes): the graph refuses
// more, so memory stays bounded.
constexpr std::uint64_t kMaxDataSharingPoolBytes = 1024ull * 1024ull * 1024ull;

struct QosSpec {
  bool reliable = true;           // RELIABLE, else BEST_EFFORT
  bool transient_local = false;   // TRANSIENT_LOCAL, else VOLATILE: late joiners get the last `depth` samples
  bool keep_all = false;          // KEEP_ALL, else KEEP_LAST depth
  int depth = 5;
  // > 0: no sample of the topic is larger than this many CDR bytes (its 4-byte
  // header included). Fast DDS then declares the topic's type bounded and
  // moves samples between its participants of one host by data sharing (the
  // writer's pool in shared memory: (2 x depth + 1) x max_sample_bytes per
  // writer, data_sharing_pool_bytes()), every other reader by its transports as before; write() refuses a
  // larger sample. 0 = unbounded (no data sharing). docs/graph.md "Large samples".
  std::uint32_t max_sample_bytes = 0;
};

// DDS-Security 1.1 with the builtin plugins (PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC encryption). Absolute paths; see docs/graph.md "Security".
struct SecurityConfig {
  std::string identity_ca;           // CA certificate (PEM) that signed every participant's identity
  std::string identity_certificate;  // this participant's certificate (PEM)
  std::string private_key;           // this participant's private key (PEM)
  std::string permissions_ca;        // CA certificate (PEM) that signed governance and permissions
  std::string governance;            // S/MIME-signed governance XML: what the domain protects
  std::string permissions;           // S/MIME-signed permissions XML: what each subject may do
};

struct TransportConfig {
  std::string middleware = "fastdds";
  int domain_id = 0;
  // Network interfaces to use (IPv4 addresses); empty = all. Tests use 127.0.0.1.
  std::vector<std::string> interfaces;
  // Unicast discovery peers (IPv4 addresses); needed where multicast is absent (loopback).
  std::vector<std::string> initial_peers;
  bool shared_memory = true;          // same-host transport, 32 MiB segment
  std::string participant_name = "vacgrasp";
  // Set = authenticated, access-controlled, encrypted DDS (Fast DDS only).
  std::optional<SecurityConfig> security;
};

// The shared memory a data-sharing writer of `q` preallocates: its history
// (depth) plus as many again and one, so a reader may lag that far behind.
inline std::uint64_t data_sharing_pool_bytes(const QosSpec& q) {
  return static_cast<std::uint64_t>(2 * q.depth + 1) * q.max_sample_bytes;
}

struct DiscoveredTopic {
  std::string name;
  std::string type_name;
  int writers = 0;
  int readers = 0;
};

class TransportWriter : public RawOutput {
 public:
  // write() with the DDS source timestamp set to `source_time_ns` (ns since
  // the Unix epoch) instead of the system clock. Under `clock: replay` every
  // write of a process carries the graph's time this way, so a sample brings
  // its replay time to the component that reads it (docs/graph.md "Clock").
  // A transport without source timestamps falls back to write().
  virtual void write_at(const std::vector<std::uint8_t>& cdr, std::int64_t source_time_ns) {
    (void)source_time_ns;
    write(cdr);
  }
};

class TransportReader {
 public:
  virtual ~TransportReader() = default;
  virtual int matched_writers() const = 0;
  // A pull reader's (Transport::create_pull_reader) oldest waiting sample, its
  // bytes copied out of the middleware on the calling thread; nullopt when
  // none waits. Other readers have none.
  virtual std::optional<RawSample> take_next() { return std::nullopt; }
};

using SampleHandler = std::function<void(RawSample&&)>;

// A pull reader's "a sample arrived": runs on a middleware thread (for a writer
// of this process, the writer's own thread inside write()) and must only queue
// a notice for the consumer, who then calls reader.take_next() on its own
// thread. Returns true when the consumer's queue was full and dropped its
// oldest notice: the reader then drops its oldest waiting sample, uncopied, so
// that notices and waiting samples stay one to one.
using SampleNotice = std::function<bool(TransportReader& reader)>;

// The longest consumer queue a pull reader serves (its middleware history is
// that long); the runtime gives longer and unbounded queues create_reader().
constexpr std::size_t kMaxPullQueueCapacity = 4096;

class Transport {
 public:
  virtual ~Transport() = default;
  virtual std::unique_ptr<TransportWriter> create_writer(const std::string& topic, const std::string& type_name,
                                                         const QosSpec& qos) = 0;
  // `on_sample` runs on a middleware thread: hand the sample over, don't work there.
  virtual std::unique_ptr<TransportReader> create_reader(const std::string& topic, const std::string& type_name,
                                                         const QosSpec& qos, SampleHandler on_sample) = 0;
  // A reader whose samples stay in the middleware until the consumer takes
  // them (take_next() on its own thread): the copy of each sample out of the
  // middleware is the consumer's CPU, at the consumer's priority, not the
  // delivering thread's. `queue_capacity` (1 .. kMaxPullQueueCapacity): the notices the
  // consumer keeps; the reader keeps that many waiting samples plus the one
  // being taken. `on_notice` runs once per sample that arrives, whether the
  // middleware reports samples one by one or several in one callback, and
  // each take_next() takes a sample that had its notice: notices and waiting
  // samples stay one to one. docs/graph.md "Input queues". This default keeps a queue of
  // samples copied by create_reader()'s handler (the copy stays on the
  // middleware thread); Fast DDS and Cyclone DDS implement it natively.
  virtual std::unique_ptr<TransportReader> create_pull_reader(const std::string& topic, const std::string& type_name,
                                                              const QosSpec& qos, std::size_t queue_capacity,
                                                              SampleNotice on_notice);
  // Every topic seen in discovery so far, ours included.
  virtual std::vector<DiscoveredTopic> discovered_topics() const = 0;
};

// Throws std::runtime_error when the middleware is unknown or fails to start.
std::unique_ptr<Transport> make_transport(const TransportConfig& config);

}  // namespace vacgrasp
