#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/mcap/writer.hpp>

#include "commands.hpp"     // tools/vacgrasp: the verbs, in-process
#include "cli_support.hpp"
#include "record_play.hpp"

#include "test_support.hpp"

using namespace vacgrasp::mcap;

namespace {

// A recording of clouds and statuses; `offset` shifts the cloud floats.
void record(const std::string& path, float offset, int clouds = 20, bool close = true,
            Compression compression = Compression::Zstd) {
  WriterOptions options;
  options.compression = compression;
  options.chunk_size_bytes = 4096;
  auto writer = std::make_unique<Writer>(path, options);
  const auto s1 = writer->add_schema("vg::PointCloud", "omgidl", vgtest::schema_text("PointCloud.idl"));
  const auto s2 = writer->add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
  const auto c1 = writer->add_channel(s1, "/camera/cloud", "cdr", {{"qos.reliability", "reliable"}});
  const auto c2 = writer->add_channel(s2, "/gripper/status", "cdr");
  writer->write_attachment({0, 0, "graph.yaml", "application/yaml", "nodes: []\n"});
  for (int i = 0; i < clouds; ++i) {
    const auto cloud = vgtest::point_cloud_cdr(i, 30, offset);
    writer->write_message(c1, i, 1'000'000'000ull + i * 33'000'000ull, 0, cloud.data(), cloud.size());
    const auto status = vgtest::vacuum_status_cdr(i, 2, -0.5);
    writer->write_message(c2, i, 1'000'000'000ull + i * 33'000'000ull + 1, 0, status.data(), status.size());
  }
  if (close) {
    writer->close();
  } else {
    writer->flush();
    // Simulate a dead writer: keep the bytes on disk, never write the summary.
    std::filesystem::copy_file(path, path + ".dead");
    writer.reset();
    std::filesystem::rename(path + ".dead", path);
  }
}

int run(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::ostringstream o, e;
  const int rc = vacgrasp::cli::bag_command(args, o, e);
  out = o.str();
  err = e.str();
  return rc;
}

TEST(BagInfo, ShowsTopicsTypesCountsDurationAndCompression) {
  vgtest::TempDir dir;
  record(dir.file("a.mcap"), 0.f);
  std::string out, err;
  ASSERT_EQ(run({"info", dir.file("a.mcap")}, out, err), 0) << err;
  EXPECT_NE(out.find("state:        complete"), std::string::npos) << out;
  EXPECT_NE(out.find("messages:     40"), std::string::npos) << out;
  EXPECT_NE(out.find("duration:     0.627 s"), std::string::npos) << out;
  EXPECT_NE(out.find("zstd"), std::string::npos) << out;
  EXPECT_NE(out.find("/camera/cloud"), std::string::npos) << out;
  EXPECT_NE(out.find("vg::PointCloud"), std::string::npos) << out;
  EXPECT_NE(out.find("qos.reliability: reliable"), std::string::npos) << out;
  EXPECT_NE(out.find("graph.yaml"), std::string::npos) << out;
}

TEST(BagInfo, CrashedFileIsReportedIncompleteWithItsReadableCounts) {
  vgtest::TempDir dir;
  record(dir.file("dead.mcap"), 0.f, 20, /*close=*/false);
  std::string out, err;
  EXPECT_EQ(run({"info", dir.file("dead.mcap")}, out, err), 1);
  EXPECT_NE(out.find("INCOMPLETE"), std::string::npos) << out;
  EXPECT_NE(out.find("messages:     40"), std::string::npos) << out;
  EXPECT_NE(out.find("without a Footer"), std::string::npos) << out;

  ASSERT_EQ(run({"recover", dir.file("dead.mcap"), "-o", dir.file("fixed.mcap")}, out, err), 0) << err;
  EXPECT_NE(out.find("recovered 40 messages"), std::string::npos) << out;
  ASSERT_EQ(run({"verify", dir.file("fixed.mcap")}, out, err), 0) << err;
  EXPECT_NE(out.find("40 decoded"), std::string::npos) << out;
}

TEST(BagDiff, EqualWithinToleranceDifferentBeyondIt) {
  vgtest::TempDir dir;
  record(dir.file("a.mcap"), 0.f);
  record(dir.file("b.mcap"), 1e-4f, 20, true, Compression::Lz4);
  std::string out, err;
  EXPECT_EQ(run({"diff", dir.file("a.mcap"), dir.file("b.mcap")}, out, err), 1) << err;
  EXPECT_NE(out.find("/camera/cloud (vg::PointCloud): 20 vs 20 messages, 20 differ"), std::string::npos) << out;
  EXPECT_NE(out.find("xyz[0]"), std::string::npos) << out;
  EXPECT_NE(out.find("/gripper/status (vg::VacuumStatus): 20 vs 20 messages, 0 differ -> same"), std::string::npos) << out;
  EXPECT_EQ(run({"diff", dir.file("a.mcap"), dir.file("b.mcap"), "--tolerance", "0.001"}, out, err), 0) << out << err;
  EXPECT_NE(out.find("no differences"), std::string::npos) << out;
}

TEST(BagDiff, MissingMessagesAndTopicsAreDifferences) {
  vgtest::TempDir dir;
  record(dir.file("a.mcap"), 0.f, 20);
  record(dir.file("b.mcap"), 0.f, 18);
  std::string out, err;
  EXPECT_EQ(run({"diff", dir.file("a.mcap"), dir.file("b.mcap")}, out, err), 1);
  EXPECT_NE(out.find("20 vs 18 messages"), std::string::npos) << out;
  EXPECT_EQ(run({"diff", dir.file("a.mcap"), dir.file("b.mcap"), "--topics", "/nope"}, out, err), 2);
  EXPECT_NE(err.find("'/nope' is in neither file"), std::string::npos) << err;
}

TEST(BagCommand, BadUsageAndBadFilesGiveClearErrors) {
  vgtest::TempDir dir;
  std::string out, err;
  EXPECT_EQ(run({}, out, err), 2);
  EXPECT_EQ(run({"frobnicate"}, out, err), 2);
  EXPECT_NE(err.find("unknown bag command 'frobnicate'"), std::string::npos);
  record(dir.file("a.mcap"), 0.f);
  EXPECT_EQ(run({"diff", dir.file("a.mcap"), dir.file("a.mcap"), "--tolerance", "-1"}, out, err), 2);
  EXPECT_NE(err.find("--tolerance: expected a number >= 0, got '-1'"), std::string::npos) << err;
  vgtest::write_bytes(dir.file("text.mcap"), {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'}, 11);
  EXPECT_EQ(run({"info", dir.file("text.mcap")}, out, err), 2);
  EXPECT_NE(err.find("offset 0: not an MCAP file"), std::string::npos) << err;
  EXPECT_EQ(run({"info", dir.file("missing.mcap")}, out, err), 2);
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
}

// Issue 14 item 13: an omgidl schema that does not parse is damage: verify
// fails (it said OK before, printing "0 decoded"), recover leaves it out.
TEST(BagVerify, FailsWhenASchemaDoesNotParseAndRecoverRepairsIt) {
  vgtest::TempDir dir;
  {
    Writer writer(dir.file("bad.mcap"));
    const auto s = writer.add_schema("vg::VacuumStatus", "omgidl", "module vg { struct VacuumStatus { long x; ");
    const auto c = writer.add_channel(s, "/gripper/status", "cdr");
    const auto status = vgtest::vacuum_status_cdr(0, 2, -0.5);
    writer.write_message(c, 0, 1000, 0, status.data(), status.size());
    writer.close();
  }
  std::string out, err;
  EXPECT_NE(run({"verify", dir.file("bad.mcap")}, out, err), 0) << out;
  EXPECT_NE(err.find("channel '/gripper/status': its omgidl schema does not parse"), std::string::npos) << err;
  ASSERT_EQ(run({"recover", dir.file("bad.mcap"), "-o", dir.file("fixed.mcap")}, out, err), 0) << err;
  EXPECT_NE(out.find("does not parse"), std::string::npos) << out;
  EXPECT_NE(out.find("recovered 1 messages"), std::string::npos) << out;
  EXPECT_EQ(run({"verify", dir.file("fixed.mcap")}, out, err), 0) << err;
}

TEST(BagEcho, PrintsDecodedMessages) {
  vgtest::TempDir dir;
  record(dir.file("a.mcap"), 0.f);
  std::string out, err;
  ASSERT_EQ(run({"echo", dir.file("a.mcap"), "--topic", "/gripper/status", "--limit", "2"}, out, err), 0) << err;
  EXPECT_NE(out.find("--- /gripper/status"), std::string::npos) << out;
  EXPECT_NE(out.find("state: GRIPPER_HOLDING"), std::string::npos) << out;
  EXPECT_EQ(out.find("/camera/cloud"), std::string::npos);
  const auto bytes = vgtest::vacuum_status_cdr(1, 0, -0.2);
  const std::string text = vacgrasp::cdr::format_message("vg::VacuumStatus", vgtest::schema_text("VacuumStatus.idl"), bytes.data(), bytes.size());
  EXPECT_NE(text.find("state: GRIPPER_IDLE"), std::string::npos) << text;
}

}  // namespace

namespace {

using vacgrasp::cli::play_params_from_args;
using vacgrasp::cli::record_params_from_args;

// The parameter maps are YAML nodes now (no YAML text in between); this
// compares one with the map the old text parameters described.
std::string same_map(const std::string& yaml_flow_text) { return vacgrasp::cli::to_flow_yaml(YAML::Load(yaml_flow_text)); }

TEST(RecordPlayCli, ArgumentsBecomeComponentParameters) {
  EXPECT_EQ(vacgrasp::cli::to_flow_yaml(record_params_from_args({"-o", "run.mcap", "/camera/cloud", "/grasp/command", "--compression", "zstd",
                                     "--split-size-mb", "500", "--attach", "g.yaml"})),
            same_map("{output: \"run.mcap\", topics: [\"/camera/cloud\", \"/grasp/command\"], compression: \"zstd\", "
            "split_size_mb: 500, attachments: [\"g.yaml\"]}"));
  EXPECT_EQ(vacgrasp::cli::to_flow_yaml(record_params_from_args({"--all", "--exclude", "^/debug/\"x", "--snapshot", "30"})),
            same_map("{output: \"recording.mcap\", all: true, exclude: \"^/debug/\\\"x\", snapshot_s: 30}"));
  EXPECT_EQ(vacgrasp::cli::to_flow_yaml(play_params_from_args({"a.mcap", "b.mcap", "--rate", "2", "--loop", "--remap", "/a:=/b", "--lockstep", "/reply"})),
            same_map("{files: [\"a.mcap\", \"b.mcap\"], rate: 2, loop: true, remap: [\"/a:=/b\"], lockstep_reply_topic: \"/reply\"}"));
  auto error = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const vacgrasp::cli::UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error([] { record_params_from_args({"-o", "x.mcap"}); }), "record: give topic names or --all");
  EXPECT_EQ(error([] { play_params_from_args({"a.mcap", "--rate", "fast"}); }), "--rate: expected a number > 0, got 'fast'");
  EXPECT_EQ(error([] { play_params_from_args({"a.mcap", "--remap", "nope"}); }), "remap: expected FROM:=TO, got 'nope'");
  EXPECT_EQ(error([] { record_params_from_args({"--all", "--compression", "gzip"}); }),
            "compression: expected none, zstd or lz4, got 'gzip'");
  EXPECT_EQ(error([] { play_params_from_args({"--bogus"}); }), "unknown option '--bogus'");
}

TEST(RecordPlayCli, PlayClockPublishesTheRecordingsTime) {
  EXPECT_EQ(vacgrasp::cli::to_flow_yaml(play_params_from_args({"a.mcap", "--clock"})),
            same_map("{files: [\"a.mcap\"], publish_clock: true}"));
  EXPECT_EQ(vacgrasp::cli::to_flow_yaml(play_params_from_args({"a.mcap", "--clock", "--clock-topic", "/sim/clock"})),
            same_map("{files: [\"a.mcap\"], publish_clock: true, clock_topic: \"/sim/clock\"}"));
  try {
    play_params_from_args({"a.mcap", "--clock-topic", "/sim/clock"});
    ADD_FAILURE() << "--clock-topic without --clock was accepted";
  } catch (const vacgrasp::cli::UsageError& e) {
    EXPECT_STREQ(e.what(), "play: --clock-topic needs --clock");
  }
}

}  // namespace
