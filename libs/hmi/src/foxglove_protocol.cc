#include <vacgrasp/hmi/foxglove_protocol.hpp>

#include <stdexcept>

#include <nlohmann/json.hpp>

namespace vacgrasp {
namespace foxglove {

using nlohmann::json;

std::string server_info_json(const std::string& name, const std::string& session_id) {
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string unadvertise_json(const std::vector<std::uint32_t>& ids) {
  return json{{"op", "unadvertise"}, {"channelIds", ids}}.dump();
}

std::string status_json(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::string message_data_frame(std::uint32_t subscription_id, std::uint64_t timestamp_ns, const std::uint8_t* payload,
                               std::size_t size) {
  std::string f;
  f.reserve(13 + size);
  f.push_back(0x01);
  for (int i = 0; i < 4; ++i) f.push_back(static_cast<char>((subscription_id >> (8 * i)) & 0xff));
  for (int i = 0; i < 8; ++i) f.push_back(static_cast<char>((timestamp_ns >> (8 * i)) & 0xff));
  f.append(reinterpret_cast<const char*>(payload), size);
  return f;
}

namespace {
std::uint32_t uint_field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_unsigned())
    throw std::invalid_argument(where + ": '" + key + "' must be a non-negative integer");
  return j[key].get<std::uint32_t>();
}
}  // namespace

ClientOp parse_client_op(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument("not a JSON object");
  if (!j.contains("op") || !j["op"].is_string()) throw std::invalid_argument("no 'op' string");
  ClientOp out;
  out.op = j["op"].get<std::string>();
  if (out.op == "subscribe") {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array())
      throw std::invalid_argument("subscribe: 'subscriptions' must be an array");
    for (const auto& s : j["subscriptions"])
      out.subscribe.emplace_back(uint_field(s, "id", "subscribe"), uint_field(s, "channelId", "subscribe"));
  } else if (out.op == "unsubscribe") {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array())
      throw std::invalid_argument("unsubscribe: 'subscriptionIds' must be an array");
    for (const auto& id : j["subscriptionIds"]) {
      if (!id.is_number_unsigned()) throw std::invalid_argument("unsubscribe: ids must be non-negative integers");
      out.unsubscribe.push_back(id.get<std::uint32_t>());
    }
  }
  return out;
}

void SendQueue::push(std::string message) {
  bytes_ += message.size();
  queue_.push_back(std::move(message));
  // Keeps at least the newest message, even when it alone is over max_bytes.
  while (queue_.size() > 1 && (queue_.size() > max_messages_ || bytes_ > max_bytes_)) {
    bytes_ -= queue_.front().size();
    queue_.pop_front();
    ++dropped_;
  }
}

bool SendQueue::pop(std::string& message) {
  if (queue_.empty()) return false;
  message = std::move(queue_.front());
  queue_.pop_front();
  bytes_ -= message.size();
  return true;
}

std::string base64(const std::uint8_t* data, std::size_t size) {
  static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < size) {
    const std::uint32_t v = (data[i] << 16) | (i + 1 < size ? data[i + 1] << 8 : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < size ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace foxglove
}  // namespace vacgrasp
