// The Foxglove WebSocket protocol (foxglove.websocket.v1), the parts a server
// that publishes needs: serverInfo, advertise / unadvertise, status, the
// client's subscribe / unsubscribe, and the binary message-data frame. Plain
// functions over text and bytes, so they are tested without a socket.
// Spec: github.com/foxglove/ws-protocol, docs/spec.md (v1).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace vacgrasp {
namespace foxglove {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";

struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "cdr" (our types) or "json" (derived, well-known types)
  std::string schema_name;      // "vg::GraspCommand", "foxglove.SceneUpdate"
  std::string schema;           // OMG IDL text or a JSON schema
  std::string schema_encoding;  // "omgidl" or "jsonschema"
};

std::string server_info_json(const std::string& name, const std::string& session_id);
std::string advertise_json(const std::vector<Channel>& channels);
std::string unadvertise_json(const std::vector<std::uint32_t>& channel_ids);
// level: 0 info, 1 warning, 2 error
std::string status_json(int level, const std::string& message);

// Binary frame: opcode 0x01, uint32 subscription id, uint64 receive time (ns), payload; little endian.
std::string message_data_frame(std::uint32_t subscription_id, std::uint64_t timestamp_ns, const std::uint8_t* payload,
                               std::size_t size);

struct ClientOp {
  std::string op;                                                   // "subscribe", "unsubscribe", or another
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscribe;  // (subscription id, channel id)
  std::vector<std::uint32_t> unsubscribe;                           // subscription ids
};
// Parses a client's text message; throws std::invalid_argument saying what is
// wrong (not JSON, no op, a subscription without an integer id).
ClientOp parse_client_op(const std::string& text);

// A client's outgoing messages: bounded by count and bytes, the oldest dropped
// and counted, so a client that does not read never holds up the publisher.
class SendQueue {
 public:
  SendQueue(std::size_t max_messages, std::size_t max_bytes) : max_messages_(max_messages), max_bytes_(max_bytes) {}
  void push(std::string message);
  bool pop(std::string& message);
  bool empty() const { return queue_.empty(); }
  std::size_t size() const { return queue_.size(); }
  std::size_t bytes() const { return bytes_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::size_t max_messages_, max_bytes_;
  std::deque<std::string> queue_;
  std::size_t bytes_ = 0;
  std::uint64_t dropped_ = 0;
};

std::string base64(const std::uint8_t* data, std::size_t size);

}  // namespace foxglove
}  // namespace vacgrasp
