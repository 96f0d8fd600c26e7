// vacgrasp topic list | hz | echo
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <thread>

#include <vacgrasp/runtime/graph.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "commands.hpp"
#include "message_printer.hpp"

namespace vacgrasp {
namespace cli {
namespace {

std::atomic<bool> g_stop{false};  // set by SIGINT
extern "C" void on_topic_signal(int) { g_stop.store(true); }

const char* kTopicUsage =
    "usage: vacgrasp topic list [OPTIONS]\n"
    "       vacgrasp topic hz TOPIC [OPTIONS] [--window N]\n"
    "       vacgrasp topic echo TOPIC [OPTIONS] [--format text|yaml|json] [--max-elements N]\n"
    "options: --domain D  --graph G.yaml (take the DDS settings of a graph)  --loopback\n"
    "         --middleware fastdds|cyclonedds (default fastdds, or the graph's)\n"
    "         --wait S (discovery time, default 2)  --count N (stop after N samples)  --duration S\n";

struct TopicOptions {
  TransportConfig transport;
  double wait_s = 2.0;
  std::uint64_t count = 0;
  double duration_s = 0;
  std::string format = "text";
  std::size_t max_elements = 16;
  std::size_t window = 50;
  std::string topic;
  const Graph* graph = nullptr;
};

using Clock = std::chrono::steady_clock;

bool wait_until(double seconds, const std::function<bool()>& done) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (done() || g_stop.load()) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

std::string find_type(Transport& transport, const std::string& topic, double wait_s) {
  std::string type;
  wait_until(wait_s, [&] {
    for (const auto& t : transport.discovered_topics()) {
      if (t.name == topic && t.writers > 0) type = t.type_name;
    }
    return !type.empty();
  });
  return type;
}

int list(const TopicOptions& o, std::ostream& out) {
  auto transport = make_transport(o.transport);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait_s));
  auto topics = transport->discovered_topics();
  std::sort(topics.begin(), topics.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& t : topics) {
    out << t.name << "  [" << t.type_name << "]  " << t.writers << " writer(s), " << t.readers << " reader(s)\n";
  }
  if (topics.empty()) out << "(no topics seen on domain " << o.transport.domain_id << " within " << o.wait_s << " s)\n";
  return 0;
}

int subscribe(const TopicOptions& o, std::ostream& out, std::ostream& err, bool hz) {
  auto transport = make_transport(o.transport);
  const std::string type = find_type(*transport, o.topic, o.wait_s);
  if (type.empty()) {
    err << "vacgrasp topic: no writer of topic '" << o.topic << "' seen on domain " << o.transport.domain_id
        << " within " << o.wait_s << " s (vacgrasp topic list shows what is there)\n";
    return 1;
  }
  QosSpec qos;
  if (o.graph != nullptr) {
    if (const TopicConfig* t = o.graph->find_topic(o.topic)) qos = t->qos;
  }
  std::mutex mutex;
  std::vector<double> arrivals_s;
  std::uint64_t received = 0;
  const auto begin = Clock::now();
  auto reader = transport->create_reader(o.topic, type, qos, [&](RawSample&& s) {
    std::lock_guard<std::mutex> lock(mutex);
    if (o.count > 0 && received >= o.count) return;
    received++;
    if (hz) {
      arrivals_s.push_back(std::chrono::duration<double>(Clock::now() - begin).count());
    } else {
      print_message(out, s, o.format, o.max_elements);
      if (o.format == "yaml") out << "---\n";
      out.flush();
    }
  });
  auto last_report = Clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
    std::lock_guard<std::mutex> lock(mutex);
    if (hz && Clock::now() - last_report >= std::chrono::seconds(1) && arrivals_s.size() >= 2) {
      last_report = Clock::now();
      const std::size_t n = std::min(arrivals_s.size(), o.window + 1);
      std::vector<double> periods;
      for (std::size_t i = arrivals_s.size() - n + 1; i < arrivals_s.size(); ++i) {
        periods.push_back(arrivals_s[i] - arrivals_s[i - 1]);
      }
      double mean = 0;
      for (double p : periods) mean += p;
      mean /= periods.size();
      double var = 0;
      for (double p : periods) var += (p - mean) * (p - mean);
      const double sd = std::sqrt(var / periods.size());
      out << std::fixed << std::setprecision(3) << "average rate: " << (mean > 0 ? 1.0 / mean : 0.0) << " Hz\n"
          << "  min: " << *std::min_element(periods.begin(), periods.end())
          << " s max: " << *std::max_element(periods.begin(), periods.end()) << " s std dev: " << sd
          << " s window: " << periods.size() + 1 << "\n";
      out.flush();
    }
    if (g_stop.load()) break;
    if (o.count > 0 && received >= o.count) break;
    if (o.duration_s > 0 && elapsed >= o.duration_s) break;
  }
  reader.reset();
  return 0;
}

}  // namespace

int topic_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? err : out) << kTopicUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string sub = args[0];
  TopicOptions o;
  Graph graph;
  std::optional<int> domain;
  std::string middleware;
  bool loopback = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--domain") domain = std::stoi(value());
    else if (a == "--middleware") middleware = value();
    else if (a == "--graph") {
      graph = load_graph_file(value());
      o.transport = graph.transport;
      o.graph = &graph;
    } else if (a == "--loopback") loopback = true;
    else if (a == "--wait") o.wait_s = std::stod(value());
    else if (a == "--count") o.count = std::stoull(value());
    else if (a == "--duration") o.duration_s = std::stod(value());
    else if (a == "--window") o.window = std::stoull(value());
    else if (a == "--max-elements") o.max_elements = std::stoull(value());
    else if (a == "--format") {
      o.format = value();
      if (o.format != "text" && o.format != "yaml" && o.format != "json") {
        err << "vacgrasp topic: --format: expected text, yaml or json, got '" << o.format << "'\n";
        return 2;
      }
    } else if (!a.empty() && a[0] == '-') {
      err << "vacgrasp topic: unknown option '" << a << "'\n" << kTopicUsage;
      return 2;
    } else if (o.topic.empty()) o.topic = a;
    else {
      err << "vacgrasp topic: unexpected argument '" << a << "'\n";
      return 2;
    }
  }
  if (domain) o.transport.domain_id = *domain;
  if (!middleware.empty()) o.transport.middleware = middleware;
  if (loopback) {
    o.transport.interfaces = {"127.0.0.1"};
    o.transport.initial_peers = {"127.0.0.1"};
  }
  o.transport.participant_name = "vacgrasp-topic";
  std::signal(SIGINT, on_topic_signal);
  std::signal(SIGTERM, on_topic_signal);
  if (sub == "list") return list(o, out);
  if (sub == "hz" || sub == "echo") {
    if (o.topic.empty()) {
      err << "vacgrasp topic " << sub << ": which topic? (vacgrasp topic list shows them)\n";
      return 2;
    }
    return subscribe(o, out, err, sub == "hz");
  }
  err << "vacgrasp topic: unknown subcommand '" << sub << "'\n" << kTopicUsage;
  return 2;
}

}  // namespace cli
}  // namespace vacgrasp
