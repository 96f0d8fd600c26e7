// Scoring a segmentation against per-point labels (mOSD convention: 0 invalid,
// 1-9 table, 20-29 object 1, 30-39 object 2, ...; one decade = one object).
#pragma once

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "vacgrasp/perception/perception.hpp"

namespace vg_test {

struct SegmentationScore {
  int objects = 0;          // labelled objects in the scene
  int found = 0;            // objects whose best cluster has IoU >= 0.5 (and that cluster matches no other better)
  int false_clusters = 0;   // clusters with IoU < 0.5 against every object
  int clusters = 0;
  std::vector<double> best_iou;  // per object
};

inline SegmentationScore score_segmentation(const std::vector<int>& labels,
                                            const std::vector<std::vector<std::uint32_t>>& clusters) {
  SegmentationScore s;
  std::map<int, std::set<std::uint32_t>> objects;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 20) objects[labels[i] / 10].insert(static_cast<std::uint32_t>(i));
  s.objects = static_cast<int>(objects.size());
  s.clusters = static_cast<int>(clusters.size());
  std::vector<std::vector<double>> iou(objects.size(), std::vector<double>(clusters.size(), 0.0));
  int oi = 0;
  for (const auto& [id, pix] : objects) {
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      std::size_t inter = 0;
      for (std::uint32_t i : clusters[c]) inter += pix.count(i);
      const double uni = static_cast<double>(pix.size() + clusters[c].size() - inter);
      iou[oi][c] = uni > 0 ? inter / uni : 0.0;
    }
    ++oi;
  }
  // IoU >= 0.5 makes the match one-to-one by construction.
  for (std::size_t o = 0; o < objects.size(); ++o) {
    double best = 0;
    for (std::size_t c = 0; c < clusters.size(); ++c) best = std::max(best, iou[o][c]);
    s.best_iou.push_back(best);
    if (best >= 0.5) ++s.found;
  }
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    double best = 0;
    for (std::size_t o = 0; o < objects.size(); ++o) best = std::max(best, iou[o][c]);
    if (best < 0.5) ++s.false_clusters;
  }
  return s;
}

}  // namespace vg_test
