// The perception's threads (WorkerPool, the `threads` parameter of the
// perception component): a parallel run gives exactly the sequential output,
// on synthetic scenes and on the real mOSD scans (skipped without them), and
// the pool itself runs every index once and reports errors like a loop. A
// PerceptionWorkspace kept across frames (the component's) changes nothing either.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scene_dump.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/worker_pool.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "synthetic_cloud.hpp"

namespace vp = vacgrasp::perception;
namespace vs = vacgrasp::synthetic;

namespace {

// The real scans: VACGRASP_REAL_DATA when set (a git worktree has no
// ../shared beside it), else ../shared/data/real beside the project.
std::string real_dir() {
  if (const char* d = std::getenv("VACGRASP_REAL_DATA")) return d;
  return std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real";
}

vp::Cloud render(const std::string& scene_file, std::uint64_t seed, const vs::Intrinsics* intrinsics = nullptr) {
  vs::Scene scene = vs::load_scene(std::string(VACGRASP_SOURCE_DIR) + "/config/scenes/" + scene_file);
  if (intrinsics) scene.intrinsics = *intrinsics;
  return vg_test::cloud_of(vs::render(scene, seed));
}

// segment() + estimate_objects() with `pool` (null: sequential), as exact text.
std::string run(const vp::Cloud& cloud, vp::WorkerPool* pool, const std::string& method = "organized") {
  vp::PerceptionConfig cfg;
  cfg.segmenter.method = method;
  const vp::Segmentation seg = vp::segment(cloud.view(), cfg.segmenter, nullptr, pool);
  vp::SceneEstimate s;
  s.objects = vp::estimate_objects(seg, cloud.view(), cfg.estimator, pool);
  s.table_found = seg.table_found;
  s.table = seg.table;
  s.status = seg.status;
  return vg_test::dump_scene(method, seg, s);
}

void expect_parallel_equals_sequential(const vp::Cloud& cloud, const std::string& name, std::size_t min_objects) {
  const std::string sequential = run(cloud, nullptr);
  // The scene must exercise the per-cluster loops, else the comparison proves nothing.
  const vp::Segmentation seg = vp::segment(cloud.view(), vp::SegmenterConfig{});
  ASSERT_GE(seg.clusters.size(), min_objects) << name;
  for (int threads : {1, 2, 4}) {
    vp::WorkerPool pool(threads);
    for (int rep = 0; rep < 2; ++rep) EXPECT_EQ(run(cloud, &pool), sequential) << name << ", " << threads << " threads";
  }
  // perceive() on a pool too (the component's call).
  vp::WorkerPool pool(3);
  const vp::SceneEstimate a = vp::perceive(cloud.view(), vp::PerceptionConfig{});
  const vp::SceneEstimate b = vp::perceive(cloud.view(), vp::PerceptionConfig{}, &pool);
  ASSERT_EQ(a.objects.size(), b.objects.size()) << name;
  vp::Segmentation none;
  EXPECT_EQ(vg_test::dump_scene(name, none, a), vg_test::dump_scene(name, none, b)) << name;
}

}  // namespace

TEST(PerceptionThreads, ParallelRunGivesTheSequentialOutputOnSyntheticScenes) {
  expect_parallel_equals_sequential(render("e2e_20_objects.yaml", 1), "e2e_20_objects 640x480", 15);
  const vs::Intrinsics hd{1280, 720, 787.5, 787.5, 639.5, 359.5};
  expect_parallel_equals_sequential(render("e2e_20_objects.yaml", 2, &hd), "e2e_20_objects 1280x720", 15);
  expect_parallel_equals_sequential(render("touching_objects.yaml", 1), "touching_objects", 2);
  expect_parallel_equals_sequential(render("stacked_boxes.yaml", 1), "stacked_boxes", 2);
}

TEST(PerceptionThreads, ParallelRunGivesTheSequentialOutputOnRealMosdScans) {
  const std::string dir = real_dir() + "/mosd";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "real data not found at " << dir << " (set VACGRASP_REAL_DATA)";
  // Complex (organized and unorganized), mixed and stacked clutter.
  for (const char* name : {"test57", "test56", "test49", "learn20"}) {
    const vp::Cloud cloud = vp::read_cloud_file(dir + "/" + name + ".pcd", {}, 0.001);
    expect_parallel_equals_sequential(cloud, name, 2);
  }
}

TEST(PerceptionThreads, TheClassicChainOnAPoolGivesItsSequentialOutput) {
  const vp::Cloud cloud = render("e2e_5_objects.yaml", 1);
  vp::WorkerPool pool(2);
  EXPECT_EQ(run(cloud, &pool, "pcl_classic"), run(cloud, nullptr, "pcl_classic"));
}

TEST(WorkerPool, RunsEveryIndexExactlyOnceForAnyThreadCount) {
  for (int threads : {1, 2, 4, 7}) {
    vp::WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t n : {0u, 1u, 2u, 5u, 1000u}) {
      std::vector<std::atomic<int>> calls(n);
      pool.for_each(n, [&](std::size_t i) { ++calls[i]; });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(calls[i].load(), 1) << threads << " threads, index " << i << " of " << n;
    }
  }
}

TEST(WorkerPool, RethrowsTheLowestIndexErrorAfterEveryCallReturned) {
  vp::WorkerPool pool(4);
  std::atomic<int> done{0};
  try {
    pool.for_each(200, [&](std::size_t i) {
      ++done;
      if (i == 150 || i == 37 || i == 90) throw std::runtime_error("index " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "index 37");
  }
  EXPECT_EQ(done.load(), 200);
  // And the pool still works afterwards.
  std::atomic<int> again{0};
  pool.for_each(10, [&](std::size_t) { ++again; });
  EXPECT_EQ(again.load(), 10);
}

TEST(WorkerPool, ACallFromInsideABatchRunsInline) {
  vp::WorkerPool pool(3);
  std::vector<std::atomic<int>> calls(8 * 8);
  pool.for_each(8, [&](std::size_t i) { pool.for_each(8, [&](std::size_t j) { ++calls[8 * i + j]; }); });
  for (std::size_t k = 0; k < calls.size(); ++k) EXPECT_EQ(calls[k].load(), 1) << k;
}

TEST(WorkerPool, FewerThanOneThreadIsRejectedWithTheValue) {
  try {
    vp::WorkerPool pool(0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "threads: expected >= 1, got 0");
  }
  EXPECT_THROW(vp::WorkerPool(-3), std::invalid_argument);
}

// One workspace over frame after frame, as the component keeps it: every
// frame's estimates are those made without one, bit for bit, also when the
// configuration's fill_seed or fill_samples changes between frames (the points
// are then made anew) and back, sequential and on a pool; and the points are
// made once per configuration, not per call.
TEST(PerceptionWorkspace, FramesAfterFramesGiveWhatNoWorkspaceGives) {
  const vp::Cloud a = render("e2e_20_objects.yaml", 1), b = render("touching_objects.yaml", 2);
  vp::PerceptionWorkspace workspace;
  vp::WorkerPool pool(2);
  struct Step { const vp::Cloud* cloud; std::uint32_t seed; int samples; vp::WorkerPool* pool; };
  const Step steps[] = {{&a, 7, 4000, nullptr}, {&b, 7, 4000, nullptr}, {&a, 7, 4000, &pool}, {&a, 3, 4000, nullptr},
                        {&b, 3, 1500, &pool},   {&a, 7, 4000, nullptr}, {&b, 7, 1, nullptr}};
  for (std::size_t k = 0; k < std::size(steps); ++k) {
    vp::PerceptionConfig cfg;
    cfg.estimator.fill_seed = steps[k].seed;
    cfg.estimator.fill_samples = steps[k].samples;
    const vp::SceneEstimate with = vp::perceive(steps[k].cloud->view(), cfg, steps[k].pool, &workspace);
    const vp::SceneEstimate without = vp::perceive(steps[k].cloud->view(), cfg);
    ASSERT_GE(without.objects.size(), 2u) << "step " << k;
    vp::Segmentation none;
    EXPECT_EQ(vg_test::dump_scene("s", none, with), vg_test::dump_scene("s", none, without)) << "step " << k;
    const vp::Segmentation seg = vp::segment(steps[k].cloud->view(), cfg.segmenter);
    vp::SceneEstimate direct;
    direct.objects = vp::estimate_objects(seg, steps[k].cloud->view(), cfg.estimator, nullptr, &workspace);
    vp::SceneEstimate plain;
    plain.objects = vp::estimate_objects(seg, steps[k].cloud->view(), cfg.estimator);
    EXPECT_EQ(vg_test::dump_scene("e", seg, direct), vg_test::dump_scene("e", seg, plain)) << "step " << k;
  }
  const auto* first = &workspace.fill_points(11, 300);
  EXPECT_EQ(&workspace.fill_points(11, 300), first);  // kept, not made again
}
