// The best case of a loaned path for vg::PointCloud in the runtime (issue 15):
// what the Fast DDS transport could do for a topic with qos.max_sample_bytes
// if it declared the topic's type *plain* (a fixed-size sample holding a length
// and the CDR bytes) and used loans. The writer loans a sample in its
// data-sharing segment (loan_sample), encodes the vg::PointCloud CDR straight
// into it (Fast CDR, the same calls as idl/messages.cc) and writes it; the reader
// takes it as a loan and decodes the vg::PointCloud straight from the segment,
// then returns the loan. No copy of the CDR bytes at all, against two (into
// and out of the segment) on the runtime's data-sharing path; the encoding and
// the decoding stay, as in the runtime's rows of bench/runtime/large_samples.sh.
//
// --probe-wire measures what such a type puts on the wire for a reader that
// cannot share (another host, Cyclone DDS, UDP only): a second participant,
// UDP only, data sharing off, reads the same topic with a raw-bytes type and
// reports the payload length it receives. Fast DDS 2.9.1 sends a loaned sample
// with length m_typeSize whatever the sample holds (DataWriterImpl::loan_sample
// sets payload.length = m_typeSize, and write() of a loaned sample never calls
// serialize()), so such a reader gets max_sample_bytes, not the CDR.
//
// --copies writer|both is the control: the writer encodes into its own buffer
// (vacgrasp::serialize_message, as Output<T>::write) and copies it into the
// loan, and with `both` the reader copies the CDR out of the loan into a
// buffer and decodes that (vacgrasp::deserialize_message): the copies of the
// runtime's data-sharing path (serialize() into the segment, deserialize() out
// of it), so this harness can be compared with transport_bench's, and `writer`
// is the half a serialize() that encodes straight into the segment would save.
//
// Latency: CLOCK_MONOTONIC before loaning and encoding, to the decoded cloud
// in the reader. Reliable, keep_last 4, 30 Hz, the runtime's data-sharing QoS.
// The writer is this program again (--role pub), exec'ed.
//
// Usage: cdr_loan_bench [--size 640x480|1280x720] [--samples 200] [--domain 97]
//                       [--copies none|writer|both]
//                       [--probe-wire [--cloud WxH]]  (clouds of WxH, default
//                       --size, sent in the type bounded for --size)
#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/allocator.hpp>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "participant.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using vgbench::now_ns;
using vgbench::Participant;

namespace {

constexpr const char* kTypeName = "vgbench::CdrFrame";
constexpr const char* kTopic = "/bench/cdr_frame";
constexpr std::uint32_t kRepresentationHeaderBytes = 4;  // Fast DDS's encapsulation in front of a loan
constexpr int kDepth = 4;

// A loaned sample: this header, then the vg::PointCloud CDR (its own 4-byte
// encapsulation included), then unused bytes up to the bound.
struct FrameHeader {
  std::int64_t stamp_ns;   // CLOCK_MONOTONIC before the writer loaned the sample
  std::uint32_t cdr_bytes; // how many CDR bytes follow
  std::uint32_t reserved;
};

std::uint8_t* frame_cdr(void* sample) { return static_cast<std::uint8_t*>(sample) + sizeof(FrameHeader); }

// The plain, bounded type: the sample is its memory, m_typeSize fixed.
class CdrFrameType : public fdds::TopicDataType {
 public:
  explicit CdrFrameType(std::uint32_t max_cdr_bytes) {
    setName(kTypeName);
    m_typeSize = kRepresentationHeaderBytes + static_cast<std::uint32_t>(sizeof(FrameHeader)) + max_cdr_bytes;
    m_isGetKeyDefined = false;
  }
  bool is_bounded() const override { return true; }
  bool is_plain() const override { return true; }
  // Only for samples that were not loaned (this bench always loans).
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    std::memcpy(payload->data + kRepresentationHeaderBytes, data, sample_bytes());
    payload->data[0] = 0;
    payload->data[1] = CDR_LE;
    payload->encapsulation = CDR_LE;
    payload->length = m_typeSize;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length < kRepresentationHeaderBytes) return false;
    std::memcpy(data, payload->data + kRepresentationHeaderBytes,
                std::min<std::uint32_t>(payload->length - kRepresentationHeaderBytes, sample_bytes()));
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    const std::uint32_t size = m_typeSize;
    return [size]() { return size; };
  }
  void* createData() override { return new std::uint64_t[(sample_bytes() + 7) / 8]; }
  void deleteData(void* data) override { delete[] static_cast<std::uint64_t*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }

 private:
  std::uint32_t sample_bytes() const { return m_typeSize - kRepresentationHeaderBytes; }
};

// What a non-sharing reader is handed: the payload's length, and the frame's
// own count of CDR bytes read from it.
struct WireSample {
  std::uint32_t payload_bytes = 0;
  std::uint32_t cdr_bytes = 0;
};

// The same type name, read as raw bytes (like the runtime's RawBytesType).
class WireProbeType : public fdds::TopicDataType {
 public:
  WireProbeType() {
    setName(kTypeName);
    m_typeSize = 64 * 1024;
    m_isGetKeyDefined = false;
  }
  bool serialize(void*, rtps::SerializedPayload_t*) override { return false; }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto* w = static_cast<WireSample*>(data);
    w->payload_bytes = payload->length;
    FrameHeader h{};
    if (payload->length >= kRepresentationHeaderBytes + sizeof(FrameHeader)) {
      std::memcpy(&h, payload->data + kRepresentationHeaderBytes, sizeof(h));
    }
    w->cdr_bytes = h.cdr_bytes;
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return []() { return 64u * 1024u; };
  }
  void* createData() override { return new WireSample(); }
  void deleteData(void* data) override { delete static_cast<WireSample*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

// The runtime's QoS of a topic with max_sample_bytes (runtime/transport/fastdds).
template <class Qos>
void data_sharing_qos(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kDepth;
  q.endpoint().history_memory_policy = rtps::PREALLOCATED_MEMORY_MODE;
  q.data_sharing().on("");
  q.resource_limits().max_samples = kDepth + 1;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = kDepth + 1;
  q.resource_limits().allocated_samples = kDepth;
}

struct CloudSize {
  std::uint32_t width = 0, height = 0;
};

CloudSize parse_size(const std::string& text) {
  const auto x = text.find('x');
  if (x == std::string::npos) throw std::invalid_argument("expected WxH, got '" + text + "'");
  return {static_cast<std::uint32_t>(std::stoul(text.substr(0, x))),
          static_cast<std::uint32_t>(std::stoul(text.substr(x + 1)))};
}

vg::PointCloud make_cloud(const CloudSize& size) {
  vg::PointCloud m;
  m.width(size.width);
  m.height(size.height);
  m.xyz(std::vector<float>(3 * static_cast<std::size_t>(size.width) * size.height, 0.5f));
  return m;
}

// The CDR bytes of a cloud (encapsulation included): the topic's bound.
std::uint32_t cdr_size(const CloudSize& size) {
  std::vector<std::uint8_t> cdr;
  vacgrasp::serialize_message(make_cloud(size), cdr);
  return static_cast<std::uint32_t>(cdr.size());
}

// serialize_any of idl/messages.cc, into caller memory: throws when the
// message does not fit in `capacity`.
std::uint32_t encode_into(const vg::PointCloud& m, std::uint8_t* out, std::uint32_t capacity) {
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(out), capacity);
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  m.serialize(cdr);
  return static_cast<std::uint32_t>(cdr.getSerializedDataLength());
}

void decode_from(const std::uint8_t* in, std::uint32_t bytes, vg::PointCloud& m) {
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<std::uint8_t*>(in)), bytes);
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.read_encapsulation();
  m.deserialize(cdr);
}

enum class Copies { none, writer, both };

Copies parse_copies(const std::string& text) {
  if (text == "none") return Copies::none;
  if (text == "writer") return Copies::writer;
  if (text == "both") return Copies::both;
  throw std::invalid_argument("--copies: expected none, writer or both, got '" + text + "'");
}

// The bench's topic on `p`, its type registered for frames of up to `max_cdr` bytes of CDR.
fdds::Topic* frame_topic(Participant& p, std::uint32_t max_cdr) {
  fdds::TypeSupport type(new CdrFrameType(max_cdr));
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(false);
  type.register_type(p.participant);
  return p.participant->create_topic(kTopic, kTypeName, fdds::TOPIC_QOS_DEFAULT);
}

int publish(int domain, int samples, std::uint32_t max_cdr, const CloudSize& cloud, int readers, Copies copies) {
  Participant p(domain, "cdr-loan-pub");
  if (!p.participant) return 1;
  fdds::Topic* topic = frame_topic(p, max_cdr);
  fdds::Publisher* pub = p.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos qos = pub->get_default_datawriter_qos();
  data_sharing_qos(qos);
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 200'000'000u);
  qos.resource_limits().extra_samples = kDepth + 1;
  fdds::DataWriter* writer = pub->create_datawriter(topic, qos);
  if (!writer) return 1;
  fdds::PublicationMatchedStatus matched;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    writer->get_publication_matched_status(matched);
  } while (matched.current_count < readers);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  vg::PointCloud m = make_cloud(cloud);
  std::vector<std::uint8_t> buffer;  // --copies: the encoded message, reused like Output<T>'s
  auto next = std::chrono::steady_clock::now();
  int failed = 0;
  for (int i = 0; i < samples; ++i) {
    const std::int64_t t = now_ns();
    void* raw = nullptr;
    if (writer->loan_sample(raw) != ReturnCode_t::RETCODE_OK) {
      failed++;
    } else {
      m.header().seq(i);
      FrameHeader h{t, 0, 0};
      try {
        if (copies == Copies::none) {
          h.cdr_bytes = encode_into(m, frame_cdr(raw), max_cdr);
        } else {
          vacgrasp::serialize_message(m, buffer);
          if (buffer.size() > max_cdr) throw std::length_error(std::to_string(buffer.size()) + " CDR bytes");
          std::memcpy(frame_cdr(raw), buffer.data(), buffer.size());
          h.cdr_bytes = static_cast<std::uint32_t>(buffer.size());
        }
      } catch (const std::exception& e) {  // Fast CDR's NotEnoughMemoryException, or the copy's check
        std::fprintf(stderr, "cdr_loan_bench: the cloud does not fit the %u-byte bound: %s\n", max_cdr, e.what());
        writer->discard_loan(raw);
        return 1;
      }
      std::memcpy(raw, &h, sizeof(h));
      if (!writer->write(raw)) failed++;  // Fast DDS 2.9: write(void*) returns bool
    }
    next += std::chrono::microseconds(33333);
    std::this_thread::sleep_until(next);
  }
  if (failed) std::fprintf(stderr, "cdr_loan_bench: %d loan/write failures\n", failed);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  return 0;
}

// The UDP-only reader of --probe-wire: records what reaches it.
class WireProbe : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    WireSample w;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      received_.push_back(w);
    }
  }
  std::vector<WireSample> received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

 private:
  std::mutex mutex_;
  std::vector<WireSample> received_;
};

int subscribe(const std::string& size_text, const std::string& cloud_text, int domain, int samples, bool probe,
              const std::string& copies_text) {
  const Copies copies = parse_copies(copies_text);
  const CloudSize size = parse_size(size_text);
  const std::uint32_t max_cdr = cdr_size(size);
  Participant p(domain, "cdr-loan-sub");
  if (!p.participant) return 1;
  fdds::Topic* topic = frame_topic(p, max_cdr);
  fdds::Subscriber* sub = p.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = sub->get_default_datareader_qos();
  data_sharing_qos(qos);
  fdds::DataReader* reader = sub->create_datareader(topic, qos);
  if (!reader) return 1;

  // --probe-wire: a reader that can only get the topic over UDP.
  std::unique_ptr<Participant> udp;
  WireProbe probe_listener;
  if (probe) {
    udp = std::make_unique<Participant>(domain, "cdr-loan-udp-reader", false);
    fdds::TypeSupport raw(new WireProbeType());
    raw->auto_fill_type_information(false);
    raw->auto_fill_type_object(false);
    raw.register_type(udp->participant);
    fdds::Topic* t = udp->participant->create_topic(kTopic, kTypeName, fdds::TOPIC_QOS_DEFAULT);
    fdds::Subscriber* s = udp->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos q = s->get_default_datareader_qos();
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = kDepth;
    q.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    q.data_sharing().off();
    if (!s->create_datareader(t, q, &probe_listener)) return 1;
  }

  const std::string count = std::to_string(samples), dom = std::to_string(domain);
  const std::string readers = probe ? "2" : "1";
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl("/proc/self/exe", "cdr_loan_bench", "--role", "pub", "--size", size_text.c_str(), "--cloud",
            cloud_text.c_str(), "--samples", count.c_str(), "--domain", dom.c_str(), "--readers", readers.c_str(),
            "--copies", copies_text.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<double> latency_ms;
  std::size_t bad = 0, loaned = 0, copied = 0;
  std::uint32_t cdr_bytes = 0;
  const CloudSize cloud = parse_size(cloud_text);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(samples / 30 + 30);
  while (static_cast<int>(latency_ms.size()) < samples && std::chrono::steady_clock::now() < deadline) {
    if (!reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100'000'000u))) {
      int status = 0;
      if (::waitpid(child, &status, WNOHANG) == child) break;  // the writer is done
      continue;
    }
    fdds::LoanableSequence<FrameHeader> data;
    fdds::SampleInfoSeq infos;
    while (reader->take(data, infos) == ReturnCode_t::RETCODE_OK) {
      (data.has_ownership() ? copied : loaned)++;
      for (fdds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
        if (!infos[i].valid_data) continue;
        const FrameHeader& h = data[i];
        vg::PointCloud m;
        try {
          if (copies == Copies::both) {
            const std::uint8_t* cdr = frame_cdr(&data[i]);
            vacgrasp::deserialize_message(std::vector<std::uint8_t>(cdr, cdr + h.cdr_bytes), m);
          } else {
            decode_from(frame_cdr(&data[i]), h.cdr_bytes, m);
          }
        } catch (const std::exception&) {
          bad++;
          continue;
        }
        latency_ms.push_back(static_cast<double>(now_ns() - h.stamp_ns) / 1e6);
        cdr_bytes = h.cdr_bytes;
        if (m.width() != cloud.width || m.height() != cloud.height || m.xyz().size() != 3ull * cloud.width * cloud.height ||
            m.xyz()[m.xyz().size() / 2] != 0.5f) {
          bad++;
        }
      }
      reader->return_loan(data, infos);
    }
  }
  ::waitpid(child, nullptr, 0);
  std::sort(latency_ms.begin(), latency_ms.end());
  static const char* const kCopies[] = {"encode into the loan, decode from it", "writer copies into the loan",
                                       "writer copies into the loan, reader copies out"};
  std::printf("fastdds data sharing, loaned plain CDR frame (%s), two processes, %s: "
              "sent %d received %zu  latency median %.2f ms  p99 %.2f ms  max %.2f ms  (%u CDR bytes/sample, bound %u, "
              "%s, %zu bad)\n",
              kCopies[static_cast<int>(copies)], size_text.c_str(), samples, latency_ms.size(), vgbench::quantile(latency_ms, 0.5),
              vgbench::quantile(latency_ms, 0.99), latency_ms.empty() ? 0.0 : latency_ms.back(), cdr_bytes, max_cdr,
              copied == 0 && loaned > 0 ? "zero-copy: loaned to the reader" : "NOT zero-copy (copied)", bad);
  if (probe) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const std::vector<WireSample> wire = probe_listener.received();
    std::uint32_t min_payload = 0, max_payload = 0;
    for (const WireSample& w : wire) {
      min_payload = min_payload == 0 ? w.payload_bytes : std::min(min_payload, w.payload_bytes);
      max_payload = std::max(max_payload, w.payload_bytes);
    }
    std::printf("wire probe: a UDP-only reader without data sharing received %zu samples of %u-%u payload bytes each "
                "for %u CDR bytes (a %ux%u cloud) in the type bounded for %s (%u CDR bytes)\n",
                wire.size(), min_payload, max_payload, wire.empty() ? 0u : wire.front().cdr_bytes, cloud.width,
                cloud.height, size_text.c_str(), max_cdr);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string role = "sub", size = "640x480", cloud, copies = "none";
  int samples = 200, domain = 97, readers = 1;
  bool probe = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--probe-wire") {
      probe = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "cdr_loan_bench: option '%s' needs a value\n", a.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--role") role = v;
    else if (a == "--size") size = v;
    else if (a == "--cloud") cloud = v;
    else if (a == "--samples") samples = std::stoi(v);
    else if (a == "--domain") domain = std::stoi(v);
    else if (a == "--readers") readers = std::stoi(v);
    else if (a == "--copies") copies = v;
    else {
      std::fprintf(stderr, "cdr_loan_bench: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (cloud.empty()) cloud = size;
  vacgrasp::tune_allocator_for_large_samples();
  try {
    if (role == "pub") {
      return publish(domain, samples, cdr_size(parse_size(size)), parse_size(cloud), readers, parse_copies(copies));
    }
    return subscribe(size, cloud, domain, samples, probe, copies);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdr_loan_bench: %s\n", e.what());
    return 2;
  }
}
