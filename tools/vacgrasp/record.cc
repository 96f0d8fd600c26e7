// vacgrasp record: a one-node graph around the recorder component.
#include <iostream>

#include <vacgrasp/mcap/records.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "record_play.hpp"

namespace vacgrasp::cli {

namespace {

// The recorder's options: CLI11 fills them, record_params() turns them into
// the component's parameters (docs/components.md "recorder").
struct RecordArgs {
  DdsOptions dds;
  std::string output = "recording.mcap";
  std::vector<std::string> topics;       // positional
  std::vector<std::string> topic_lists;  // --topics T1,T2
  bool all = false;
  std::string exclude, compression;
  std::vector<std::string> attachments;
  bool no_snapshot_on_fault = false;
  // --option: parameter, kept as the text given (validated as a number).
  std::vector<std::pair<std::string, std::string>> numbers;
};

struct NumberOption {
  const char* option;
  const char* param;
  double min;
  bool strict;
  const char* help;
};

const NumberOption kNumbers[] = {
    {"--chunk-size-kib", "chunk_size_kib", 1, false, "MCAP chunk size (default 4096)"},
    {"--flush-interval-ms", "flush_interval_ms", 0, false, "flush to disk at least this often (default 500)"},
    {"--split-size-mb", "split_size_mb", 0, false, "start a new file after X MB (0: never)"},
    {"--split-duration-s", "split_duration_s", 0, false, "start a new file after X seconds (0: never)"},
    {"--snapshot", "snapshot_s", 0, false, "snapshot mode: keep the last SECONDS in memory, write on SIGUSR1"},
    {"--snapshot-max-mb", "snapshot_max_mb", 0, true, "snapshot buffer limit (default 1024)"},
    {"--stats-period-s", "stats_period_s", 0, false, "print statistics every X seconds (0: never; default 5)"},
};

void add_record_options(CLI::App& app, RecordArgs& a, std::vector<std::string>& number_texts) {
  app.add_option("TOPIC", a.topics, "topics to record");
  app.add_option("-o,--output", a.output, "the MCAP file (default recording.mcap)")->type_name("FILE");
  app.add_option("--topics", a.topic_lists, "more topics to record")->allow_extra_args(false)->type_name("T1,T2");
  app.add_flag("--all", a.all, "record every topic discovered");
  app.add_option("--exclude", a.exclude, "never record topics matching this regex")->type_name("REGEX");
  app.add_option("--compression", a.compression, "chunk compression (default none)")->type_name("none|zstd|lz4");
  number_texts.resize(std::size(kNumbers));
  for (std::size_t i = 0; i < std::size(kNumbers); ++i) {
    const NumberOption& n = kNumbers[i];
    app.add_option(n.option, number_texts[i], n.help)->check(number_at_least(n.min, n.strict))->type_name("X");
  }
  app.add_flag("--no-snapshot-on-fault", a.no_snapshot_on_fault,
               "do not write a snapshot when the gripper reports a fault");
  app.add_option("--attach", a.attachments, "store this file in the recording")->allow_extra_args(false)->type_name("FILE");
  add_dds_options(app, a.dds);
}

YAML::Node record_params(const CLI::App& app, const RecordArgs& a, const std::vector<std::string>& number_texts) {
  std::vector<std::string> topics = a.topics;
  for (const auto& t : split_commas(a.topic_lists)) topics.push_back(t);
  if (!a.all && topics.empty()) throw UsageError("record: give topic names or --all");
  YAML::Node p;
  p["output"] = a.output;
  for (const auto& t : topics) p["topics"].push_back(t);
  if (a.all) p["all"] = true;
  if (!a.exclude.empty()) p["exclude"] = a.exclude;
  if (!a.compression.empty()) {
    try {
      mcap::parse_compression(a.compression);  // names the accepted values
    } catch (const std::exception& e) {
      throw UsageError(e.what());
    }
    p["compression"] = a.compression;
  }
  for (std::size_t i = 0; i < std::size(kNumbers); ++i)
    if (app.count(kNumbers[i].option)) p[kNumbers[i].param] = number_texts[i];
  if (a.no_snapshot_on_fault) p["snapshot_on_fault"] = false;
  std::vector<std::string> attachments = a.attachments;
  if (!a.dds.graph_path.empty()) attachments.push_back(a.dds.graph_path);  // the deployment the recording came from
  for (const auto& f : attachments) p["attachments"].push_back(f);
  return p;
}

const char* kAbout = "records topics to an MCAP file (the recorder component in a one-node graph)";

}  // namespace

YAML::Node record_params_from_args(const std::vector<std::string>& args) {
  CLI::App app(kAbout, "vacgrasp record");
  RecordArgs a;
  std::vector<std::string> numbers;
  add_record_options(app, a, numbers);
  std::ostringstream help;
  if (!parse_args(app, args, help)) throw UsageError("--help");
  return record_params(app, a, numbers);
}

int record_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app(kAbout, "vacgrasp record");
  RecordArgs a;
  std::vector<std::string> numbers;
  add_record_options(app, a, numbers);
  YAML::Node params;
  try {
    if (!parse_args(app, args, out)) return 0;
    params = record_params(app, a, numbers);
  } catch (const UsageError& e) {
    return usage_error(err, "record", e.what());
  }
  params["shutdown_on_error"] = true;  // a failed recording (disk full) ends `vacgrasp record` with status 1
  return run_one_node("record", "recorder", params, app, a.dds, err);
}

}  // namespace vacgrasp::cli
