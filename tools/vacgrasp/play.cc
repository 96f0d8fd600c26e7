// vacgrasp play: a one-node graph around the player component.
#include <iostream>

#include <vacgrasp/recording/player.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "record_play.hpp"

namespace vacgrasp::cli {

namespace {

struct PlayArgs {
  DdsOptions dds;
  std::vector<std::string> files;
  std::string rate, max_loops, start_offset, lockstep_timeout, wait_for_readers;  // numbers, as given
  bool loop = false, as_fast_as_possible = false, clock = false;
  std::string clock_topic;
  std::vector<std::string> topic_lists, remaps;
  std::string lockstep, lockstep_type, lockstep_topics;
};

void add_play_options(CLI::App& app, PlayArgs& a) {
  app.add_option("FILE", a.files, "recordings to play, in order");
  app.add_option("--rate", a.rate, "playback speed factor (default 1)")->check(number_at_least(0, true))->type_name("R");
  app.add_flag("--loop", a.loop, "start again at the end");
  app.add_option("--max-loops", a.max_loops, "with --loop: stop after N passes (0: never)")
      ->check(number_at_least(0))->type_name("N");
  app.add_option("--topics", a.topic_lists, "play only these topics")->allow_extra_args(false)->type_name("T1,T2");
  app.add_option("--start-offset", a.start_offset, "skip the first S seconds")->check(number_at_least(0))->type_name("S");
  app.add_option("--remap", a.remaps, "publish topic FROM as TO")->allow_extra_args(false)->type_name("FROM:=TO");
  app.add_flag("--as-fast-as-possible", a.as_fast_as_possible, "ignore the recorded timing");
  app.add_option("--lockstep", a.lockstep, "publish the next message after each reply on this topic")
      ->type_name("REPLY_TOPIC");
  app.add_option("--lockstep-type", a.lockstep_type, "the reply topic's type (default: discovered)")->type_name("TYPE");
  app.add_option("--lockstep-topics", a.lockstep_topics, "topics that wait for a reply (default all)")
      ->type_name("T1,T2");
  app.add_option("--lockstep-timeout", a.lockstep_timeout, "give up waiting for a reply after S (default 10)")
      ->check(number_at_least(0, true))->type_name("S");
  app.add_option("--wait-for-readers", a.wait_for_readers, "wait up to S for readers before playing (default 2)")
      ->check(number_at_least(0))->type_name("S");
  app.add_flag("--clock", a.clock,
               "publish the recording's time on the clock topic before each message, and run on it (clock: replay)");
  app.add_option("--clock-topic", a.clock_topic, "with --clock: the clock topic (default /clock)")->type_name("T");
  add_dds_options(app, a.dds);
}

YAML::Node play_params(const PlayArgs& a) {
  if (a.files.empty()) throw UsageError("play: give the recording FILE to play");
  YAML::Node p;
  for (const auto& f : a.files) p["files"].push_back(f);
  if (!a.rate.empty()) p["rate"] = a.rate;
  if (a.loop) p["loop"] = true;
  if (!a.max_loops.empty()) p["max_loops"] = a.max_loops;
  for (const auto& t : split_commas(a.topic_lists)) p["topics"].push_back(t);
  if (!a.start_offset.empty()) p["start_offset_s"] = a.start_offset;
  for (const auto& r : a.remaps) {
    try {
      mcap::PlayerOptions::parse_remap(r);  // "remap: expected FROM:=TO, got 'nope'"
    } catch (const std::exception& e) {
      throw UsageError(e.what());
    }
    p["remap"].push_back(r);
  }
  if (a.as_fast_as_possible) p["as_fast_as_possible"] = true;
  if (!a.lockstep.empty()) p["lockstep_reply_topic"] = a.lockstep;
  if (!a.lockstep_type.empty()) p["lockstep_reply_type"] = a.lockstep_type;
  for (const auto& t : split_commas(a.lockstep_topics)) p["lockstep_topics"].push_back(t);
  if (!a.lockstep_timeout.empty()) p["lockstep_timeout_s"] = a.lockstep_timeout;
  if (!a.wait_for_readers.empty()) p["wait_for_readers_s"] = a.wait_for_readers;
  if (a.clock) p["publish_clock"] = true;
  if (!a.clock_topic.empty()) {
    if (!a.clock) throw UsageError("play: --clock-topic needs --clock");
    p["clock_topic"] = a.clock_topic;
  }
  return p;
}

const char* kAbout = "plays MCAP recordings back onto their topics (the player component in a one-node graph)";

}  // namespace

YAML::Node play_params_from_args(const std::vector<std::string>& args) {
  CLI::App app(kAbout, "vacgrasp play");
  PlayArgs a;
  add_play_options(app, a);
  std::ostringstream help;
  if (!parse_args(app, args, help)) throw UsageError("--help");
  return play_params(a);
}

int play_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app(kAbout, "vacgrasp play");
  PlayArgs a;
  add_play_options(app, a);
  YAML::Node params;
  try {
    if (!parse_args(app, args, out)) return 0;
    params = play_params(a);
    if (a.clock) a.dds.replay_clock_topic = a.clock_topic.empty() ? "/clock" : a.clock_topic;
  } catch (const UsageError& e) {
    return usage_error(err, "play", e.what());
  }
  return run_one_node("play", "player", params, app, a.dds, err);
}

}  // namespace vacgrasp::cli
