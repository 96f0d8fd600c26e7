#include <vacgrasp/mcap/cli.hpp>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <vacgrasp/mcap/player.hpp>
#include <vacgrasp/mcap/records.hpp>

namespace vacgrasp::mcap {

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + quote(items[i]);
  return out + "]";
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string number(const std::string& option, const std::string& text, double min, bool strict) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v) && (strict ? v > min : v >= min)) return text;
  } catch (const std::logic_error&) {
  }
  std::ostringstream s;
  s << option << ": expected a number " << (strict ? "> " : ">= ") << min << ", got '" << text << "'";
  throw McapError(s.str());
}

// Walks the arguments: `flags` take no value, `valued` take one.
struct Args {
  std::vector<std::string> positional;
  std::multimap<std::string, std::string> values;
  std::set<std::string> flags;
};

Args parse(const std::vector<std::string>& args, const std::set<std::string>& flags, const std::set<std::string>& valued) {
  Args a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& x = args[i];
    if (x.size() > 1 && x[0] == '-') {
      if (flags.count(x)) {
        a.flags.insert(x);
        continue;
      }
      if (!valued.count(x)) throw McapError("unknown option '" + x + "'");
      if (i + 1 >= args.size()) throw McapError(x + ": needs a value");
      a.values.emplace(x, args[++i]);
    } else {
      a.positional.push_back(x);
    }
  }
  return a;
}

std::string last(const Args& a, const std::string& k) {
  auto range = a.values.equal_range(k);
  std::string v;
  for (auto it = range.first; it != range.second; ++it) v = it->second;
  return v;
}

}  // namespace

std::string record_usage() {
  return "usage: vacgrasp record [-o FILE] [TOPIC...] [--all] [--exclude REGEX] [--compression none|zstd|lz4]\n"
         "         [--chunk-size-kib N] [--flush-interval-ms N] [--split-size-mb X] [--split-duration-s X]\n"
         "         [--snapshot SECONDS] [--snapshot-max-mb X] [--no-snapshot-on-fault] [--attach FILE]...\n"
         "         [--stats-period-s X]\n";
}

std::string play_usage() {
  return "usage: vacgrasp play FILE [FILE...] [--rate R] [--loop] [--topics T1,T2] [--start-offset S]\n"
         "         [--remap FROM:=TO]... [--as-fast-as-possible] [--lockstep REPLY_TOPIC] [--lockstep-type TYPE]\n"
         "         [--lockstep-topics T1,T2] [--lockstep-timeout S] [--wait-for-readers S]\n";
}

std::string record_params_from_args(const std::vector<std::string>& args) {
  const Args a = parse(args, {"--all", "--no-snapshot-on-fault"},
                       {"-o", "--output", "--exclude", "--compression", "--chunk-size-kib", "--flush-interval-ms",
                        "--split-size-mb", "--split-duration-s", "--snapshot", "--snapshot-max-mb", "--attach",
                        "--stats-period-s", "--topics"});
  std::vector<std::string> topics = a.positional;
  for (auto [it, end] = a.values.equal_range("--topics"); it != end; ++it)
    for (const auto& t : split(it->second)) topics.push_back(t);
  const bool all = a.flags.count("--all") > 0;
  if (!all && topics.empty()) throw McapError("record: give topic names or --all");
  std::string output = last(a, "-o");
  if (output.empty()) output = last(a, "--output");
  if (output.empty()) output = "recording.mcap";
  std::ostringstream p;
  p << "{output: " << quote(output);
  if (!topics.empty()) p << ", topics: " << list(topics);
  if (all) p << ", all: true";
  if (!last(a, "--exclude").empty()) p << ", exclude: " << quote(last(a, "--exclude"));
  if (!last(a, "--compression").empty()) {
    parse_compression(last(a, "--compression"));  // validates
    p << ", compression: " << quote(last(a, "--compression"));
  }
  const std::map<std::string, std::pair<std::string, double>> numbers = {
      {"--chunk-size-kib", {"chunk_size_kib", 1}},      {"--flush-interval-ms", {"flush_interval_ms", 0}},
      {"--split-size-mb", {"split_size_mb", 0}},        {"--split-duration-s", {"split_duration_s", 0}},
      {"--snapshot", {"snapshot_s", 0}},                {"--snapshot-max-mb", {"snapshot_max_mb", 0}},
      {"--stats-period-s", {"stats_period_s", 0}}};
  for (const auto& [option, param] : numbers) {
    const std::string v = last(a, option);
    if (!v.empty()) p << ", " << param.first << ": " << number(option, v, param.second, option == "--snapshot-max-mb");
  }
  if (a.flags.count("--no-snapshot-on-fault")) p << ", snapshot_on_fault: false";
  std::vector<std::string> attachments;
  for (auto [it, end] = a.values.equal_range("--attach"); it != end; ++it) attachments.push_back(it->second);
  if (!attachments.empty()) p << ", attachments: " << list(attachments);
  p << "}";
  return p.str();
}

std::string play_params_from_args(const std::vector<std::string>& args) {
  const Args a = parse(args, {"--loop", "--as-fast-as-possible"},
                       {"--rate", "--topics", "--start-offset", "--remap", "--lockstep", "--lockstep-type",
                        "--lockstep-topics", "--lockstep-timeout", "--wait-for-readers", "--max-loops"});
  if (a.positional.empty()) throw McapError("play: give the recording FILE to play");
  std::ostringstream p;
  p << "{files: " << list(a.positional);
  if (!last(a, "--rate").empty()) p << ", rate: " << number("--rate", last(a, "--rate"), 0, true);
  if (a.flags.count("--loop")) p << ", loop: true";
  if (!last(a, "--max-loops").empty()) p << ", max_loops: " << number("--max-loops", last(a, "--max-loops"), 0, false);
  std::vector<std::string> topics;
  for (auto [it, end] = a.values.equal_range("--topics"); it != end; ++it)
    for (const auto& t : split(it->second)) topics.push_back(t);
  if (!topics.empty()) p << ", topics: " << list(topics);
  if (!last(a, "--start-offset").empty())
    p << ", start_offset_s: " << number("--start-offset", last(a, "--start-offset"), 0, false);
  std::vector<std::string> remaps;
  for (auto [it, end] = a.values.equal_range("--remap"); it != end; ++it) {
    PlayerOptions::parse_remap(it->second);  // validates FROM:=TO
    remaps.push_back(it->second);
  }
  if (!remaps.empty()) p << ", remap: " << list(remaps);
  if (a.flags.count("--as-fast-as-possible")) p << ", as_fast_as_possible: true";
  if (!last(a, "--lockstep").empty()) p << ", lockstep_reply_topic: " << quote(last(a, "--lockstep"));
  if (!last(a, "--lockstep-type").empty()) p << ", lockstep_reply_type: " << quote(last(a, "--lockstep-type"));
  if (!last(a, "--lockstep-topics").empty()) p << ", lockstep_topics: " << list(split(last(a, "--lockstep-topics")));
  if (!last(a, "--lockstep-timeout").empty())
    p << ", lockstep_timeout_s: " << number("--lockstep-timeout", last(a, "--lockstep-timeout"), 0, true);
  if (!last(a, "--wait-for-readers").empty())
    p << ", wait_for_readers_s: " << number("--wait-for-readers", last(a, "--wait-for-readers"), 0, false);
  p << "}";
  return p.str();
}

}  // namespace vacgrasp::mcap
