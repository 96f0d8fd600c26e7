// The operator page's HTTP server (cpp-httplib): the page and its script from
// files compiled in (nothing is fetched from elsewhere), the events pushed as
// server-sent events, the latest camera frame as /frame.bmp, and the control
// endpoints, refused unless the graph enables them.
//
//   GET  /  /hmi.js  /hmi.css   the page (libs/hmi/web/)
//   GET  /events                text/event-stream of the EventHub
//   GET  /frame.bmp             the latest frame (404 before the first)
//   GET  /healthz               "ok"
//   POST /api/trigger, /api/reset   202 and on_control(name) when controls are on;
//                               403 (and any other POST: 403 too) when off
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <vacgrasp/hmi/event_hub.hpp>

namespace httplib {
class Server;
}

namespace vacgrasp {
namespace hmi {

struct WebServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  bool controls = false;
  std::size_t max_clients = 8;         // event streams at once; one more gets 503
  std::size_t max_queued_events = 256;  // per client, oldest dropped beyond
};

// The page's files, compiled in from libs/hmi/web (generated assets.cc).
struct Asset {
  const char* path;
  const char* content_type;
  const char* text;
};
const Asset* find_asset(const std::string& path);

class WebServer {
 public:
  // Binds the address; throws std::runtime_error naming it when it cannot.
  WebServer(WebServerOptions options, std::function<void(const std::string& command)> on_control);
  ~WebServer();  // stop()
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  void start();  // serves on a thread of its own
  void stop();   // closes every stream, joins the thread; idempotent

  EventHub& hub() { return hub_; }
  void set_frame(std::string bmp);
  int port() const { return port_; }
  std::string url() const;

 private:
  WebServerOptions options_;
  std::function<void(const std::string&)> on_control_;
  EventHub hub_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::mutex frame_mutex_;
  std::shared_ptr<const std::string> frame_;  // shared: a response may still send the previous one
};

}  // namespace hmi
}  // namespace vacgrasp
