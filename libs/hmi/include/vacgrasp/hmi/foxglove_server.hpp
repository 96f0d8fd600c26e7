// A foxglove.websocket.v1 server on websocketpp + standalone asio (Debian's
// libwebsocketpp-dev, libasio-dev). Channels are added as topics appear; each
// client's subscriptions get the message-data frames through the client's own
// bounded SendQueue, so a client that never reads costs a bounded amount of
// memory and never blocks publish(): its oldest frames are dropped and counted.
//
// Threads: publish(), add_channel() and stats() from any thread (the
// component's); the sockets on the server's own asio thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vacgrasp/hmi/foxglove_protocol.hpp>

namespace vacgrasp {
namespace foxglove {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8765;
  std::string name = "vacgrasp";
  std::size_t queue_messages = 200;            // per client
  std::size_t queue_bytes = 64u << 20;         // per client
  std::size_t socket_high_water_bytes = 4u << 20;  // stop handing frames to a socket holding this much unsent
};

struct ClientStats {
  std::string remote;
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;
  std::size_t queued = 0;
  std::size_t subscriptions = 0;
};

class Server {
 public:
  // Listens at once; throws std::runtime_error naming the address when it cannot.
  Server(ServerOptions options, std::function<void(const std::string&)> log_warning);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  void start();
  void stop();  // idempotent

  // Returns the channel id; advertises it to every connected client.
  std::uint32_t add_channel(Channel channel);
  bool has_subscribers(std::uint32_t channel_id) const;
  void publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, const std::uint8_t* data, std::size_t size);
  std::vector<ClientStats> stats() const;
  std::uint64_t dropped_total() const;  // including clients gone
  int port() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace foxglove
}  // namespace vacgrasp
