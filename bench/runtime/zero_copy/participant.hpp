// The loopback participant of the bench-only Fast DDS programs of this folder
// (UDP for discovery with 127.0.0.1 as initial peer, the 32 MiB SHM transport
// beside it, as the runtime's transport), and the percentile they report.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

namespace vgbench {

namespace fdds = eprosima::fastdds::dds;

// CLOCK_MONOTONIC: comparable between the processes of one host.
inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Participant {
  // shared_memory false: UDP only, so the participant can only get samples
  // through RTPS messages on the wire (no SHM transport, no data sharing).
  Participant(int domain, const char* name, bool shared_memory = true) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
    qos.name(name);
    qos.transport().use_builtin_transports = false;
    if (shared_memory) {
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      shm->segment_size(32u * 1024u * 1024u);
      qos.transport().user_transports.push_back(shm);
    }
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    udp->sendBufferSize = 4u * 1024u * 1024u;
    udp->receiveBufferSize = 4u * 1024u * 1024u;
    qos.transport().user_transports.push_back(udp);
    eprosima::fastrtps::rtps::Locator_t peer;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    participant = factory->create_participant(domain, qos);
  }
  ~Participant() {
    if (participant) {
      participant->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    }
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  fdds::DomainParticipant* participant = nullptr;
};

// The q-quantile of sorted values (0 when empty).
inline double quantile(const std::vector<double>& sorted, double q) {
  return sorted.empty() ? 0.0 : sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * sorted.size()))];
}

}  // namespace vgbench
