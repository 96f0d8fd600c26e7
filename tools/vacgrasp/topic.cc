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

#include "cli_support.hpp"
#include "commands.hpp"
#include "message_printer.hpp"

namespace vacgrasp {
namespace cli {
namespace {

std::atomic<bool> g_stop{false};  // set by SIGINT
extern "C" void on_topic_signal(int) { g_stop.store(true); }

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
  cdr::SchemaCache schemas;
  const auto begin = Clock::now();
  auto reader = transport->create_reader(o.topic, type, qos, [&](RawSample&& s) {
    std::lock_guard<std::mutex> lock(mutex);
    if (o.count > 0 && received >= o.count) return;
    received++;
    if (hz) {
      arrivals_s.push_back(std::chrono::duration<double>(Clock::now() - begin).count());
    } else {
      print_message(out, schemas, s, o.format, o.max_elements);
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
  TopicOptions o;
  Graph graph;
  std::string graph_path;
  std::optional<int> domain;
  int domain_value = 0;
  std::string middleware;
  bool loopback = false;
  CLI::App app("list, echo or measure the rate of the topics of a running graph", "vacgrasp topic");
  app.require_subcommand(0, 1);
  // The options every sub-command takes (the DDS settings, how long to look).
  auto common = [&](CLI::App* sub) {
    sub->add_option("--domain", domain_value, "DDS domain id")->type_name("D");
    sub->add_option("--graph", graph_path, "take the DDS settings (and topic QoS) of a graph")->type_name("G.yaml");
    sub->add_flag("--loopback", loopback, "discover and talk over 127.0.0.1 only");
    sub->add_option("--middleware", middleware, "DDS implementation (default fastdds, or the graph's)")
        ->type_name("fastdds|cyclonedds");
    sub->add_option("--wait", o.wait_s, "discovery time (default 2)")->check(number_at_least(0))->type_name("S");
    sub->add_option("--count", o.count, "stop after N samples")->check(number_at_least(0))->type_name("N");
    sub->add_option("--duration", o.duration_s, "stop after S seconds")->check(number_at_least(0))->type_name("S");
  };
  CLI::App* list_cmd = app.add_subcommand("list", "the topics seen on the domain, their types and endpoints");
  common(list_cmd);
  CLI::App* hz_cmd = app.add_subcommand("hz", "the rate of a topic, every second");
  hz_cmd->add_option("TOPIC", o.topic, "the topic name");
  hz_cmd->add_option("--window", o.window, "periods averaged (default 50)")->check(number_at_least(1))->type_name("N");
  common(hz_cmd);
  CLI::App* echo_cmd = app.add_subcommand("echo", "print the samples of a topic, decoded from their IDL schema");
  echo_cmd->add_option("TOPIC", o.topic, "the topic name");
  echo_cmd->add_option("--format", o.format, "text (default), yaml or json (one line per sample)")
      ->check(one_of({"text", "yaml", "json"}));
  echo_cmd->add_option("--max-elements", o.max_elements, "items of each sequence shown (default 16, 0 = all)")
      ->check(number_at_least(0))->type_name("N");
  common(echo_cmd);
  try {
    if (!args.empty() && !args[0].empty() && args[0][0] != '-' && !has_subcommand(app, args[0]))
      throw UsageError("unknown subcommand '" + args[0] + "' (list, hz or echo)");
    if (!parse_args(app, args, out)) return 0;
    if (app.get_subcommands().empty()) {
      if (args.empty()) {
        err << app.help();
        return 2;
      }
      throw UsageError("unknown subcommand '" + args[0] + "' (list, hz or echo)");
    }
  } catch (const UsageError& e) {
    return usage_error(err, "topic", e.what());
  }
  const std::string sub = app.get_subcommands()[0]->get_name();
  if (!graph_path.empty()) {
    graph = load_graph_file(graph_path);
    o.transport = graph.transport;
    o.graph = &graph;
  }
  if (app.get_subcommands()[0]->count("--domain")) domain = domain_value;
  if (domain) o.transport.domain_id = *domain;
  if (!middleware.empty()) o.transport.middleware = middleware;
  if (o.transport.middleware == "inproc") {
    // An inproc graph's topics exist only inside the process that runs it.
    err << "vacgrasp topic: middleware inproc connects the components of one process only; this separate process"
           " cannot see an inproc graph: run the graph with middleware fastdds or cyclonedds to inspect its topics\n";
    return 2;
  }
  if (loopback) {
    o.transport.interfaces = {"127.0.0.1"};
    o.transport.initial_peers = {"127.0.0.1"};
  }
  o.transport.participant_name = "vacgrasp-topic";
  std::signal(SIGINT, on_topic_signal);
  std::signal(SIGTERM, on_topic_signal);
  if (sub == "list") return list(o, out);
  if (o.topic.empty()) {
    err << "vacgrasp topic " << sub << ": which topic? (vacgrasp topic list shows them)\n";
    return 2;
  }
  return subscribe(o, out, err, sub == "hz");
}

}  // namespace cli
}  // namespace vacgrasp
