// mOSD segmentation scores: per scene, labelled objects found as their own
// cluster (IoU >= 0.5) and false clusters, for the organized fast path and the
// classic PCL chain, and (ours) how many clusters carry merged_suspected
// (QUALITY_MERGED_SUSPECTED: may hold several objects). Data: ../shared/data/real/mosd (relative to the project root)
// or the folder given as argv[1].
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mosd_score.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";
  if (!std::filesystem::is_directory(dir)) {
    std::printf("mOSD data not found at %s: skipped\n", dir.c_str());
    return 0;
  }
  const char* scenes[] = {"learn0", "learn5", "learn10", "learn17", "learn20", "learn25", "learn33", "learn38", "learn44"};
  std::printf("%-8s | %-38s | %-28s\n", "scene", "organized: found/obj false flagged ms", "pcl_classic: found/obj false ms");
  int tot_obj = 0, found[2] = {0, 0}, falses[2] = {0, 0}, flagged = 0;
  for (const char* name : scenes) {
    const std::string path = dir + "/" + name + ".pcd";
    if (!std::filesystem::exists(path)) continue;
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    std::printf("%-8s", name);
    for (int m = 0; m < 2; ++m) {
      vp::SegmenterConfig cfg;
      cfg.method = m == 0 ? "organized" : "pcl_classic";
      vp::StageTiming t;
      const auto t0 = std::chrono::steady_clock::now();
      const vp::Segmentation seg = vp::segment(cloud.view(), cfg, &t);
      (void)t0;
      const vg_test::SegmentationScore s = vg_test::score_segmentation(labels, seg);
      if (m == 0) tot_obj += s.objects;
      found[m] += s.found;
      falses[m] += s.false_clusters;
      int flags = 0;
      for (const auto& c : seg.clusters) flags += c.merged_suspected ? 1 : 0;
      if (m == 0) {
        flagged += flags;
        std::printf(" | %2d/%-2d %2d false %2d flagged %6.1f ms   ", s.found, s.objects, s.false_clusters, flags,
                    t.crop_ms + t.downsample_ms + t.table_ms + t.cluster_ms);
      } else {
        std::printf(" | %2d/%-2d %2d false %6.1f ms   ", s.found, s.objects, s.false_clusters,
                    t.crop_ms + t.downsample_ms + t.table_ms + t.cluster_ms);
      }
    }
    std::printf("\n");
  }
  std::printf("%-8s | %2d/%-2d %2d false %2d flagged            | %2d/%-2d %2d false\n", "total", found[0], tot_obj,
              falses[0], flagged, found[1], tot_obj, falses[1]);
  return 0;
}
