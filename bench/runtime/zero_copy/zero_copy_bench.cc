// Fast DDS data sharing (zero-copy) between two processes on one host: a bounded,
// plain cloud type (PlainCloud.idl), samples loaned from the writer's shared
// memory (loan_sample) and taken as loans by the reader (no serialisation, no
// copy through a transport). The counterpart of `transport_bench --pair fastdds
// fastdds --size WxH`, today's path (vg::PointCloud, CDR, SHM transport).
//
// Latency: from CLOCK_MONOTONIC taken before the writer loans and fills the
// sample (the frame is copied into the loan once: a camera driver would write
// it there) to the reader holding the sample after take(). Reliable, keep_last 4,
// 30 Hz. The writer is this program again (--role pub), exec'ed.
//
// Usage: zero_copy_bench [--size 640x480|1280x720] [--samples 200] [--domain 97]
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "PlainCloudPubSubTypes.h"
#include "participant.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace {

using vgbench::now_ns;
using vgbench::Participant;

template <typename Cloud>
fdds::DataWriterQos writer_qos(fdds::Publisher* p) {
  fdds::DataWriterQos q = p->get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 4;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  q.data_sharing().automatic();
  q.resource_limits().max_samples = 5;
  q.resource_limits().allocated_samples = 5;
  return q;
}

template <typename Cloud>
fdds::DataReaderQos reader_qos(fdds::Subscriber* s) {
  fdds::DataReaderQos q = s->get_default_datareader_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 4;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.data_sharing().automatic();
  q.resource_limits().max_samples = 5;
  q.resource_limits().allocated_samples = 5;
  return q;
}

template <typename Cloud, typename PubSub>
int publish(int domain, int samples, std::uint32_t width, std::uint32_t height) {
  Participant p(domain, "zero-copy-pub");
  if (!p.participant) return 1;
  fdds::TypeSupport type(new PubSub());
  type.register_type(p.participant);
  fdds::Topic* topic = p.participant->create_topic("/bench/plain_cloud", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* pub = p.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriter* writer = pub->create_datawriter(topic, writer_qos<Cloud>(pub));
  if (!writer) return 1;
  fdds::PublicationMatchedStatus matched;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    writer->get_publication_matched_status(matched);
  } while (matched.current_count == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::vector<float> frame(static_cast<std::size_t>(width) * height * 3, 0.5f);  // the camera's frame
  auto next = std::chrono::steady_clock::now();
  int failed = 0;
  for (int i = 0; i < samples; ++i) {
    const std::int64_t t = now_ns();
    void* raw = nullptr;
    if (writer->loan_sample(raw) != ReturnCode_t::RETCODE_OK) {
      failed++;
    } else {
      Cloud* c = static_cast<Cloud*>(raw);
      c->stamp_ns(t);
      c->seq(static_cast<std::uint32_t>(i));
      c->width(width);
      c->height(height);
      std::memcpy(c->xyz().data(), frame.data(), frame.size() * sizeof(float));
      if (!writer->write(raw)) failed++;  // Fast DDS 2.9: write(void*) returns bool
    }
    next += std::chrono::microseconds(33333);
    std::this_thread::sleep_until(next);
  }
  if (failed) std::fprintf(stderr, "zero_copy_bench: %d loan/write failures\n", failed);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  return 0;
}

template <typename Cloud, typename PubSub>
int subscribe(const char* self, const std::string& size, int domain, int samples) {
  Participant p(domain, "zero-copy-sub");
  if (!p.participant) return 1;
  fdds::TypeSupport type(new PubSub());
  type.register_type(p.participant);
  fdds::Topic* topic = p.participant->create_topic("/bench/plain_cloud", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = p.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReader* reader = sub->create_datareader(topic, reader_qos<Cloud>(sub));
  if (!reader) return 1;
  const std::string count = std::to_string(samples), dom = std::to_string(domain);
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl(self, self, "--role", "pub", "--size", size.c_str(), "--samples", count.c_str(), "--domain", dom.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<double> latency_ms;
  std::size_t bad = 0, zero_copy = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(samples / 30 + 30);
  while (static_cast<int>(latency_ms.size()) < samples && std::chrono::steady_clock::now() < deadline) {
    if (!reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100'000'000u))) {
      int status = 0;
      if (::waitpid(child, &status, WNOHANG) == child) break;  // the writer is done
      continue;
    }
    fdds::LoanableSequence<Cloud> data;
    fdds::SampleInfoSeq infos;
    while (reader->take(data, infos) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now = now_ns();
      for (fdds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
        if (!infos[i].valid_data) continue;
        const Cloud& c = data[i];
        if (c.width() * c.height() * 3 != c.xyz().size() || c.xyz()[c.xyz().size() / 2] != 0.5f) bad++;
        latency_ms.push_back(static_cast<double>(now - c.stamp_ns()) / 1e6);
      }
      if (!data.has_ownership()) zero_copy++;
      reader->return_loan(data, infos);
    }
  }
  ::waitpid(child, nullptr, 0);
  std::sort(latency_ms.begin(), latency_ms.end());
  auto pct = [&](double q) { return vgbench::quantile(latency_ms, q); };
  std::printf("fastdds data sharing (loans), two processes, %s: sent %d received %zu  latency median %.2f ms  p99 %.2f ms"
              "  max %.2f ms  (%zu bytes/sample, %s, %zu bad)\n",
              size.c_str(), samples, latency_ms.size(), pct(0.5), pct(0.99), latency_ms.empty() ? 0.0 : latency_ms.back(),
              sizeof(Cloud), zero_copy > 0 ? "zero-copy: loaned to the reader" : "NOT zero-copy (copied)", bad);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string role = "sub", size = "640x480";
  int samples = 200, domain = 97;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--role") role = v;
    else if (a == "--size") size = v;
    else if (a == "--samples") samples = std::stoi(v);
    else if (a == "--domain") domain = std::stoi(v);
    else {
      std::fprintf(stderr, "zero_copy_bench: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (size == "640x480") {
    if (role == "pub") return publish<vgbench::PlainCloud640x480, vgbench::PlainCloud640x480PubSubType>(domain, samples, 640, 480);
    return subscribe<vgbench::PlainCloud640x480, vgbench::PlainCloud640x480PubSubType>("/proc/self/exe", size, domain, samples);
  }
  if (size == "1280x720") {
    if (role == "pub") return publish<vgbench::PlainCloud1280x720, vgbench::PlainCloud1280x720PubSubType>(domain, samples, 1280, 720);
    return subscribe<vgbench::PlainCloud1280x720, vgbench::PlainCloud1280x720PubSubType>("/proc/self/exe", size, domain, samples);
  }
  std::fprintf(stderr, "zero_copy_bench: --size: expected 640x480 or 1280x720, got '%s'\n", size.c_str());
  return 2;
}
