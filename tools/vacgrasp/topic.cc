// vacgrasp topic list | hz | echo | delay
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <optional>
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

// The type of o.topic's writers, or "" after saying on `err` that none was seen.
std::string writer_type(Transport& transport, const TopicOptions& o, std::ostream& err) {
  const std::string type = find_type(transport, o.topic, o.wait_s);
  if (type.empty()) {
    err << "vacgrasp topic: no writer of topic '" << o.topic << "' seen on domain " << o.transport.domain_id
        << " within " << o.wait_s << " s (vacgrasp topic list shows what is there)\n";
  }
  return type;
}

// The topic's QoS in --graph, else the defaults.
QosSpec topic_qos(const TopicOptions& o) {
  if (o.graph != nullptr) {
    if (const TopicConfig* t = o.graph->find_topic(o.topic)) return t->qos;
  }
  return QosSpec{};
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

// `topic delay`: the age of each sample at arrival, against its header's
// source_stamp (camera time: the whole pipeline) and stamp (when its writer
// made it: the last hop), over a sliding window of samples. Ages are taken on
// the system clock, which is what Context::now() stamps with under `clock:
// system` (with `clock: replay` the stamps are the recording's time and the
// ages mean nothing); between hosts they include the hosts' clock offset.
struct DelaySample {
  std::optional<double> source_age_ms;  // nullopt: source_stamp not set (0)
  double stamp_age_ms = 0;
  double arrival_s = 0;  // steady clock, since the subscription
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t at = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  return v[at];
}

void print_ages(std::ostream& out, const char* label, const std::vector<double>& ages_ms) {
  out << label;
  if (ages_ms.empty()) {
    out << "not set (0) in every sample of the window\n";
    return;
  }
  out << "median " << percentile(ages_ms, 0.5) << " ms  p90 " << percentile(ages_ms, 0.9) << " ms  p99 "
      << percentile(ages_ms, 0.99) << " ms  max " << *std::max_element(ages_ms.begin(), ages_ms.end()) << " ms\n";
}

void print_delay_report(std::ostream& out, const std::deque<DelaySample>& window) {
  std::vector<double> source, stamp;
  for (const DelaySample& d : window) {
    if (d.source_age_ms) source.push_back(*d.source_age_ms);
    stamp.push_back(d.stamp_age_ms);
  }
  out << std::fixed << std::setprecision(3);
  print_ages(out, "source_stamp age: ", source);
  print_ages(out, "stamp age:        ", stamp);
  const double span_s = window.back().arrival_s - window.front().arrival_s;
  out << "rate: ";
  if (window.size() >= 2 && span_s > 0) out << static_cast<double>(window.size() - 1) / span_s << " Hz";
  else out << "(one sample)";
  out << "  window: " << window.size() << " samples\n";
  out.flush();
}

// The message's Header as the schema says (libs/cdr), so any of our types works.
bool has_header(const idl::StructDef& root) {
  return !root.members.empty() && root.members[0].name == "header" &&
         root.members[0].type->kind == idl::Kind::Struct && root.members[0].type->struct_def->name == "vg::Header";
}

std::optional<std::int64_t> read_time_ns(const idl::StructDef& root, const RawSample& s, const std::string& field) {
  const auto sec = cdr::read_number(root, s.cdr.data(), s.cdr.size(), "header." + field + ".sec");
  const auto nsec = cdr::read_number(root, s.cdr.data(), s.cdr.size(), "header." + field + ".nanosec");
  if (!sec || !nsec) return std::nullopt;
  return static_cast<std::int64_t>(*sec) * 1000000000 + static_cast<std::int64_t>(*nsec);
}

int delay(const TopicOptions& o, std::ostream& out, std::ostream& err) {
  auto transport = make_transport(o.transport);
  const std::string type = writer_type(*transport, o, err);
  if (type.empty()) return 1;
  cdr::SchemaCache schemas;
  const idl::StructDef* root = nullptr;
  try {
    root = &schemas.root(type, message_schema_idl(type));
  } catch (const std::exception& e) {
    err << "vacgrasp topic delay: topic '" << o.topic << "' has type " << type << ", whose schema is unknown here: "
        << e.what() << "\n";
    return 1;
  }
  if (!has_header(*root)) {
    err << "vacgrasp topic delay: topic '" << o.topic << "' has type " << type
        << ", which has no Header (its first member is not 'header: vg::Header'), so its samples carry no stamp"
           " to measure the delay against\n";
    return 1;
  }
  const QosSpec qos = topic_qos(o);
  std::mutex mutex;
  std::deque<DelaySample> window;
  std::uint64_t received = 0, undecodable = 0;
  const auto begin = Clock::now();
  auto reader = transport->create_reader(o.topic, type, qos, [&](RawSample&& s) {
    const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
    std::optional<std::int64_t> stamp, source;
    try {
      stamp = read_time_ns(*root, s, "stamp");
      source = read_time_ns(*root, s, "source_stamp");
    } catch (const std::exception&) {  // malformed bytes: counted, never fatal
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (o.count > 0 && received >= o.count) return;
    if (!stamp || !source) {
      undecodable++;
      return;
    }
    received++;
    DelaySample d;
    d.stamp_age_ms = static_cast<double>(now_ns - *stamp) / 1e6;
    if (*source != 0) d.source_age_ms = static_cast<double>(now_ns - *source) / 1e6;
    d.arrival_s = std::chrono::duration<double>(Clock::now() - begin).count();
    window.push_back(d);
    if (window.size() > o.window) window.pop_front();
  });
  auto last_report = Clock::now();
  bool reported_last = false;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
    std::lock_guard<std::mutex> lock(mutex);
    const bool done = g_stop.load() || (o.count > 0 && received >= o.count) || (o.duration_s > 0 && elapsed >= o.duration_s);
    if (!window.empty() && (done || Clock::now() - last_report >= std::chrono::seconds(1))) {
      last_report = Clock::now();
      print_delay_report(out, window);
      reported_last = true;
    }
    if (done) break;
  }
  reader.reset();
  if (undecodable > 0) err << "vacgrasp topic delay: " << undecodable << " sample(s) could not be decoded\n";
  if (!reported_last) err << "vacgrasp topic delay: no sample received on '" << o.topic << "'\n";
  return reported_last ? 0 : 1;
}

int subscribe(const TopicOptions& o, std::ostream& out, std::ostream& err, bool hz) {
  auto transport = make_transport(o.transport);
  const std::string type = writer_type(*transport, o, err);
  if (type.empty()) return 1;
  const QosSpec qos = topic_qos(o);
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
  CLI::App app("list, echo or measure the rate or delay of the topics of a running graph", "vacgrasp topic");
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
  CLI::App* delay_cmd = app.add_subcommand(
      "delay", "the age of each sample against its header's source_stamp and stamp, median/p90/p99/max, every second");
  delay_cmd->add_option("TOPIC", o.topic, "the topic name");
  delay_cmd->add_option("--window", o.window, "samples the figures cover (default 100)")
      ->check(number_at_least(1))->type_name("N");
  common(delay_cmd);
  CLI::App* echo_cmd = app.add_subcommand("echo", "print the samples of a topic, decoded from their IDL schema");
  echo_cmd->add_option("TOPIC", o.topic, "the topic name");
  echo_cmd->add_option("--format", o.format, "text (default), yaml or json (one line per sample)")
      ->check(one_of({"text", "yaml", "json"}));
  echo_cmd->add_option("--max-elements", o.max_elements, "items of each sequence shown (default 16, 0 = all)")
      ->check(number_at_least(0))->type_name("N");
  common(echo_cmd);
  try {
    if (!args.empty() && !args[0].empty() && args[0][0] != '-' && !has_subcommand(app, args[0]))
      throw UsageError("unknown subcommand '" + args[0] + "' (list, hz, echo or delay)");
    if (!parse_args(app, args, out)) return 0;
    if (app.get_subcommands().empty()) {
      if (args.empty()) {
        err << app.help();
        return 2;
      }
      throw UsageError("unknown subcommand '" + args[0] + "' (list, hz, echo or delay)");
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
  if (sub == "delay") {
    if (!delay_cmd->count("--window")) o.window = 100;
    return delay(o, out, err);
  }
  return subscribe(o, out, err, sub == "hz");
}

}  // namespace cli
}  // namespace vacgrasp
