// Command-line front ends of the recorder and player components, for the
// `vacgrasp record` / `vacgrasp play` verbs: they turn the arguments into the
// component's parameter map (YAML flow text), so the CLI runs a one-node graph
//   components: [{id: record, plugin: recorder, params: <record_params_from_args(...)>}]
// Throws McapError naming the bad argument (`--rate: expected a number > 0, got 'x'`).
#pragma once

#include <string>
#include <vector>

namespace vacgrasp::mcap {

// vacgrasp record [-o FILE] [TOPIC...] [--all] [--exclude REGEX] [--compression none|zstd|lz4]
//   [--chunk-size-kib N] [--flush-interval-ms N] [--split-size-mb X] [--split-duration-s X]
//   [--snapshot S] [--snapshot-max-mb X] [--no-snapshot-on-fault] [--attach FILE]... [--stats-period-s X]
std::string record_params_from_args(const std::vector<std::string>& args);
std::string record_usage();

// vacgrasp play FILE [FILE...] [--rate R] [--loop] [--topics T1,T2] [--start-offset S]
//   [--remap FROM:=TO]... [--as-fast-as-possible] [--lockstep REPLY_TOPIC] [--lockstep-type TYPE]
//   [--lockstep-topics T1,T2] [--lockstep-timeout S] [--wait-for-readers S]
std::string play_params_from_args(const std::vector<std::string>& args);
std::string play_usage();

}  // namespace vacgrasp::mcap
