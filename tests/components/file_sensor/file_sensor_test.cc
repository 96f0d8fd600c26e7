// file_sensor on the test harness: the files it reads, the clouds it
// publishes on each tick of the harness clock, the errors it reports.
// As a `vacgrasp run` process over DDS: tests/integration/file_sensor_process_test.cc.
#include <gtest/gtest.h>

#include <vacgrasp/cloud_io/cloud_io.hpp>
#include <vacgrasp/testing/harness.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

using vacgrasp::ConfigError;
using vacgrasp::testing::ComponentHarness;
using vacgrasp::testing::HarnessOptions;

namespace {

namespace fs = std::filesystem;

// A fresh folder under the build tree's tmp, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::path(VACGRASP_TEST_TMP) / (name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

HarnessOptions camera() {
  HarnessOptions o;
  o.id = "cam";
  o.source = "g.yaml";
  return o;
}

std::string construct_error(const std::string& params) {
  try {
    ComponentHarness h("file_sensor", params, camera());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(FileSensorComponent, PublishesEveryFileOfAFolderInOrderOnePerTick) {
  TempDir dir("file_sensor_folder_harness");
  fs::create_directories(dir.path() / "clouds");
  for (int i = 0; i < 3; ++i) {
    vacgrasp::cloud_io::CloudFrame f;
    f.width = 2 + i;
    f.height = 1;
    for (std::uint32_t p = 0; p < f.width; ++p) f.xyz.insert(f.xyz.end(), {0.0f, 0.0f, 1.0f + i});
    vacgrasp::cloud_io::save_pcd((dir.path() / "clouds" / ("f" + std::to_string(i) + ".pcd")).string(), f);
  }
  ComponentHarness h("file_sensor", "{path: " + (dir.path() / "clouds").string() + ", rate_hz: 20}", camera());
  h.start();  // the first tick: the first file
  ASSERT_EQ(h.outputs<vg::PointCloud>("cloud").size(), 1u) << h.log_text();
  h.advance(0.05);  // one period: the second file
  EXPECT_EQ(h.outputs<vg::PointCloud>("cloud").size(), 2u);
  h.advance(1.0);  // the third, then nothing more: no loop
  h.stop();
  const auto clouds = h.outputs<vg::PointCloud>("cloud");
  ASSERT_EQ(clouds.size(), 3u) << h.log_text();
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(clouds[i].header().seq(), i);
    EXPECT_EQ(clouds[i].width(), 2 + i);
    EXPECT_EQ(clouds[i].height(), 1u);
    EXPECT_EQ(clouds[i].header().frame_id(), "ccs");
    ASSERT_EQ(clouds[i].xyz().size(), 3u * (2 + i));
    EXPECT_FLOAT_EQ(clouds[i].xyz()[2], 1.0f + i);
  }
  // Stamped with the graph clock of its tick, 50 ms apart.
  const auto ns = [](const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); };
  EXPECT_EQ(ns(clouds[0].header().stamp()), vacgrasp::testing::kHarnessEpochNs);
  EXPECT_EQ(ns(clouds[1].header().stamp()) - ns(clouds[0].header().stamp()), 50000000);
  EXPECT_NE(h.log_text().find("all 3 file(s) published"), std::string::npos) << h.log_text();
  EXPECT_EQ(h.published().front().sample.topic, "/cloud");
}

TEST(FileSensorComponent, ABrokenFileIsAConfigurationErrorNamingTheFile) {
  TempDir dir("file_sensor_bad_harness");
  std::ofstream(dir.file("broken.pcd")) << "garbage\n";
  const std::string e = construct_error("{path: " + dir.file("broken.pcd") + "}");
  EXPECT_NE(e.find("component 'cam': path: " + dir.file("broken.pcd") + ":1: not a valid pcd file"), std::string::npos)
      << e;
}

TEST(FileSensorComponent, DepthPngNeedsIntrinsicsAndSaysSo) {
  const std::string e = construct_error("{path: x.pcd, intrinsics: [1, 2, 3]}");
  EXPECT_NE(e.find("intrinsics: expected 4 numbers, got 3"), std::string::npos) << e;
  EXPECT_NE(e.find("g.yaml:1:"), std::string::npos) << e;
}

// Issue 14: a missing `path` is reported against `path`, not `intrinsics_file`.
TEST(FileSensorComponent, MissingPathIsReportedAgainstPathEvenWithAnIntrinsicsFile) {
  TempDir dir("file_sensor_k_path");
  std::ofstream(dir.file("k.yaml")) << "fx: 500\nfy: 500\ncx: 1\ncy: 1\n";
  const std::string e =
      construct_error("{path: " + dir.file("none/*.pcd") + ", intrinsics_file: " + dir.file("k.yaml") + "}");
  EXPECT_NE(e.find("component 'cam': path: "), std::string::npos) << e;
  EXPECT_EQ(e.find("intrinsics_file"), std::string::npos) << e;
}

// Issue 14 items 1, 2: max_input_points is the graph's limit; a file over it is
// refused at start-up (preload) and skipped with its error mid-run.
TEST(FileSensorComponent, MaxInputPointsRefusesAtStartAndSkipsMidRun) {
  TempDir dir("file_sensor_limit");
  vacgrasp::cloud_io::CloudFrame f;
  f.width = 5;
  f.height = 1;
  for (int p = 0; p < 5; ++p) f.xyz.insert(f.xyz.end(), {0.0f, 0.0f, 1.0f});
  vacgrasp::cloud_io::save_pcd(dir.file("a.pcd"), f);
  const std::string e = construct_error("{path: " + dir.file("a.pcd") + ", max_input_points: 4}");
  EXPECT_NE(e.find("component 'cam': path: " + dir.file("a.pcd") + ": POINTS 5 is more than max_input_points (4)"),
            std::string::npos)
      << e;
  // The crash: a binary_compressed file with both sizes 0, read mid-run.
  std::ofstream(dir.file("b.pcd"), std::ios::binary)
      << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4\nPOINTS 4\nDATA binary_compressed\n" << std::string(8, '\0');
  ComponentHarness h("file_sensor", "{path: " + dir.path().string() + ", preload: false, rate_hz: 10}", camera());
  h.start();
  h.advance(0.1);
  h.advance(0.1);
  h.stop();
  ASSERT_EQ(h.outputs<vg::PointCloud>("cloud").size(), 1u) << h.log_text();
  EXPECT_NE(h.log_text().find("skipped: " + dir.file("b.pcd") + ": not a valid pcd file"), std::string::npos)
      << h.log_text();
}

}  // namespace

TEST(FileSensorComponent, ATriggeredCameraPublishesTheNextFileOncePerTriggerStampedAfterIt) {
  TempDir dir("file_sensor_triggered_harness");
  for (int i = 0; i < 2; ++i) {
    vacgrasp::cloud_io::CloudFrame f;
    f.width = 2 + i;
    f.height = 1;
    for (std::uint32_t p = 0; p < f.width; ++p) f.xyz.insert(f.xyz.end(), {0.0f, 0.0f, 1.0f});
    vacgrasp::cloud_io::save_pcd((dir.path() / ("f" + std::to_string(i) + ".pcd")).string(), f);
  }
  HarnessOptions o = camera();
  o.inputs["trigger"] = {"/camera/trigger"};
  ComponentHarness h("file_sensor", "{path: " + dir.path().string() + ", rate_hz: 20, loop: true}", o);
  h.start();
  h.advance(1.0);
  EXPECT_TRUE(h.outputs<vg::PointCloud>("cloud").empty());  // not free-running
  const auto ns = [](const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); };
  vg::CellTrigger t;
  t.command(vg::CELL_CMD_TRIGGER);
  // A trigger stamped later than the camera's clock (another host's): the frame is still after it.
  t.header().stamp(vacgrasp::Context::to_time(h.now_ns() + 5000000));
  h.push("trigger", t);
  h.advance(0.5);
  h.push("trigger", t);
  const auto clouds = h.outputs<vg::PointCloud>("cloud");
  ASSERT_EQ(clouds.size(), 2u);
  EXPECT_EQ(clouds[0].width(), 2u);
  EXPECT_EQ(clouds[1].width(), 3u);
  EXPECT_GT(ns(clouds[0].header().stamp()), ns(t.header().stamp()));
}
